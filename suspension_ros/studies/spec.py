"""What a study varies: ``--grid`` and ``--random`` specifications, parsed and checked.

A specification names one parameter of the quarter car's loop and the values it takes:

- grid, ``[node:]name=start:stop:n`` (``n`` points evenly spaced from start to stop, both
  included, as ``numpy.linspace``) or ``[node:]name=a,b,c`` (a list; one value is a list of one);
- random, ``[node:]name=normal:mean:sd``, ``uniform:low:high`` (low included, high not) or
  ``int:low:high`` (both included); the draws are made by :mod:`~suspension_ros.studies.variants`.

``node`` is a loop node (``road_generator``, ``quarter_car_plant``, ``controller``, ``actuator``),
one of the short names of :data:`NODE_ALIASES` (``road``, ``plant``), or ``shared`` or nothing:
every node that declares the parameter, as a ``-p name:=value`` without a node. Each value
becomes an override ``[node:]name:=value`` for
:func:`~suspension_ros.core.scenario.load_scenario`, written in the parameter's ROS 2 type: a
whole number given for a double parameter is written ``300.0`` (a study converts where ``-p``
refuses), and a linspace of an integer parameter must fall on whole numbers. Every grid value,
and each bound of a distribution, is checked with
:func:`~suspension_ros.core.parameters.validate_value` as ``load_scenario`` checks an override,
so a value out of range gives the message ``suspension-sim -p`` gives, before anything runs.
"""

from __future__ import annotations

import difflib
import json
import math
from dataclasses import dataclass
from typing import Any, Literal, Mapping

import numpy as np

from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.names import LOOP_NODES
from suspension_ros.core.parameters import (
    FloatArray,
    ParamSpec,
    ParamValue,
    specs_of,
    validate_value,
)
from suspension_ros.core.scenario import parse_override

#: Short node names a study accepts beside the loop's node names; None: every node that
#: declares the parameter (the shared values under ``/**``).
NODE_ALIASES: dict[str, str | None] = {
    'plant': 'quarter_car_plant',
    'road': 'road_generator',
    'shared': None,
}

#: Distributions of ``--random``.
DISTRIBUTIONS = ('normal', 'uniform', 'int')
Distribution = Literal['normal', 'uniform', 'int']

GRID_SYNTAX = (
    '[node:]name=start:stop:n or [node:]name=a,b,c, e.g. '
    'controller:skyhook_gain_n_s_per_m=500:4000:8 or plant:sprung_mass_kg=250,300,350'
)
RANDOM_SYNTAX = (
    '[node:]name=normal:mean:sd, uniform:low:high or int:low:high, e.g. '
    'plant:sprung_mass_kg=normal:300:20 or road:iso_seed=int:1:100000'
)


class SpecError(SuspensionError):
    """A ``--grid``, ``--random`` or ``-p`` specification that cannot be used (what, and how)."""


@dataclass(frozen=True)
class Target:
    """One parameter of the loop, as a study names it.

    Attributes
    ----------
    node : str or None
        The loop node, or None for every node that declares ``name``.
    name : str
        The parameter name (dotted for a nested one).
    specs : tuple of (str, ParamSpec)
        Each declaring loop node (the one node, or every one for None) and its declaration.
    """

    node: str | None
    name: str
    specs: tuple[tuple[str, ParamSpec], ...]

    @property
    def spec(self) -> ParamSpec:
        """The declaration (type, unit, range) of the first declaring node."""
        return self.specs[0][1]

    @property
    def column(self) -> str:
        """The table column and override target: ``node:name`` (``name`` when shared)."""
        return self.name if self.node is None else f'{self.node}:{self.name}'

    def override(self, value: ParamValue) -> str:
        """The ``[node:]name:=value`` override that sets this parameter to ``value``."""
        return f'{self.column}:={format_value(value)}'


@dataclass(frozen=True)
class GridSpec:
    """A ``--grid``: the parameter and its values, in the parameter's type, in order."""

    text: str
    target: Target
    values: tuple[ParamValue, ...]


@dataclass(frozen=True)
class RandomSpec:
    """A ``--random``: the parameter and its distribution.

    ``a``, ``b``: mean and standard deviation (normal), low and high (uniform: [low, high);
    int: [low, high], whole numbers), in the parameter's unit.
    """

    text: str
    target: Target
    distribution: Distribution
    a: float | int
    b: float | int


def format_value(value: ParamValue) -> str:
    """``value`` as the text of an override that reads back as the same value and type.

    Floats as ``repr`` (exact, always with a dot or an exponent), bools as ``true``/``false``,
    text as it is unless YAML would read it as something else (then JSON-quoted).
    """
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        parsed = parse_override(f'x:={value}')[2] if value.strip() else ''
        return value if parsed == value else json.dumps(value)
    raise SpecError(f'{value!r}: a study varies numbers, bools and text, not arrays')


def _type_words(spec: ParamSpec) -> str:
    return {float: 'a double', int: 'an integer', bool: 'a bool', str: 'a text'}.get(
        spec.type, 'an array'
    )


def resolve_target(text: str, node_params: Mapping[str, tuple[type, ...]], what: str) -> Target:
    """The :class:`Target` that ``[node:]name`` names (``what``: the option, for messages).

    Raises
    ------
    SpecError
        A node that is neither a loop node nor an alias, a parameter no such node declares (with
        the closest names), or an array parameter.
    """
    node_text, _, name = text.strip().rpartition(':')
    name, node_text = name.strip(), node_text.strip()
    if not name:
        raise SpecError(f'{what}: no parameter name; write [node:]name, e.g. plant:sprung_mass_kg')
    if not node_text:
        node: str | None = None
    elif node_text in NODE_ALIASES:
        node = NODE_ALIASES[node_text]
    elif node_text in LOOP_NODES:
        node = node_text
    else:
        aliases = ', '.join(f'{a} ({n or "every node"})' for a, n in NODE_ALIASES.items())
        raise SpecError(
            f'{what}: unknown node {node_text!r}; a study varies the parameters of the loop '
            f'nodes {", ".join(LOOP_NODES)} (short names: {aliases})'
        )
    nodes = LOOP_NODES if node is None else (node,)
    found = tuple(
        (n, s) for n in nodes for g in node_params[n] for s in specs_of(g) if s.name == name
    )
    if not found:
        names = sorted({s.name for n in nodes for g in node_params[n] for s in specs_of(g)})
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
        hint = f'; did you mean {" or ".join(close)}?' if close else ''
        where = (
            f'node {node} declares no parameter'
            if node is not None
            else f'no loop node ({", ".join(LOOP_NODES)}) declares a parameter'
        )
        raise SpecError(
            f'{what}: {where} {name!r}{hint} '
            '(every parameter: docs/parameters.md or suspension-params)'
        )
    if found[0][1].type in (tuple, FloatArray):
        raise SpecError(f'{what}: {name} is an array parameter; a study varies single values')
    return Target(node, name, found)


def check_value(target: Target, value: ParamValue, what: str) -> None:
    """Check ``value`` for every declaring node as ``load_scenario`` checks an override.

    Raises
    ------
    SpecError
        Wrong type, out of range, not finite or not one of the choices: ``what: `` followed by
        the message ``suspension-sim -p`` would give.
    """
    override = target.override(value)
    for node, spec in target.specs:
        try:
            validate_value(spec, value, f'override {override!r}: {node}')
        except SuspensionError as exc:
            raise SpecError(f'{what}: {exc}') from None


def _number(text: str, what: str, role: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise SpecError(f'{what}: {role} {text.strip()!r} is not a number') from None
    if not math.isfinite(value):
        raise SpecError(f'{what}: {role} {text.strip()!r} must be finite')
    return value


def _whole(text: str, what: str, role: str) -> int:
    try:
        return int(text.strip())
    except ValueError:
        raise SpecError(f'{what}: {role} {text.strip()!r} is not a whole number') from None


def _linspace(target: Target, parts: list[str], what: str) -> tuple[ParamValue, ...]:
    kind = target.spec.type
    if kind not in (float, int):
        raise SpecError(
            f'{what}: start:stop:n is a range of numbers, and {target.name} is '
            f'{_type_words(target.spec)} parameter; list its values instead (a,b)'
        )
    start = _number(parts[0], what, 'start')
    stop = _number(parts[1], what, 'stop')
    n = _whole(parts[2], what, 'the number of points n')
    if n < 1:
        raise SpecError(f'{what}: the number of points n = {n} must be at least 1')
    points = np.linspace(start, stop, n)
    if kind is float:
        return tuple(float(p) for p in points)
    whole = np.round(points)
    if not np.all(np.abs(points - whole) <= 1e-9 * np.maximum(1.0, np.abs(points))):
        step = (stop - start) / (n - 1) if n > 1 else 0.0
        raise SpecError(
            f'{what}: {target.name} is an integer parameter and the points are {step:g} apart, '
            'not a whole number; choose start, stop and n so that (stop - start) / (n - 1) is '
            'whole, or list the values (a,b,c)'
        )
    return tuple(int(p) for p in whole)


def _list_value(target: Target, item: str, what: str) -> ParamValue:
    raw = item.strip()
    if not raw:
        raise SpecError(f'{what}: an empty value in the list; write a,b,c without empty items')
    try:
        value: Any = parse_override(f'x:={raw}')[2]
    except SuspensionError as exc:
        raise SpecError(f'{what}: value {raw!r}: {exc}') from None
    kind = target.spec.type
    if kind is float and type(value) is int:
        # A study writes the parameter's type for the user: 300 for a double is 300.0.
        return float(value)
    if kind is str and not isinstance(value, str):
        # YAML 1.1 reads on/off/yes/no as bools; a text parameter means the text.
        return raw
    return value


def parse_grid(text: str, node_params: Mapping[str, tuple[type, ...]]) -> GridSpec:
    """Parse and check one ``--grid`` specification (syntax: :data:`GRID_SYNTAX`).

    Raises
    ------
    SpecError
        Bad syntax, an unknown node or parameter, a value of the wrong type or out of range (the
        message of ``-p``), a repeated value.
    """
    what = f'--grid {text}'
    target_text, sep, values_text = text.partition('=')
    if not sep or not target_text.strip() or not values_text.strip():
        raise SpecError(f'{what}: expected {GRID_SYNTAX}')
    target = resolve_target(target_text, node_params, what)
    parts = values_text.split(':')
    if ',' not in values_text and len(parts) == 3:
        values = _linspace(target, parts, what)
    elif ',' not in values_text and len(parts) > 1:
        raise SpecError(
            f'{what}: {values_text.strip()!r} is neither start:stop:n (three parts) nor a list '
            f'a,b,c; expected {GRID_SYNTAX}'
        )
    else:
        values = tuple(_list_value(target, item, what) for item in values_text.split(','))
    seen: set[Any] = set()
    for value in values:
        key = (type(value), value)
        if key in seen:
            raise SpecError(f'{what}: the value {format_value(value)} is given twice')
        seen.add(key)
        check_value(target, value, what)
    return GridSpec(text, target, values)


def parse_random(text: str, node_params: Mapping[str, tuple[type, ...]]) -> RandomSpec:
    """Parse and check one ``--random`` specification (syntax: :data:`RANDOM_SYNTAX`).

    The bounds are checked as values of the parameter (normal: the mean; uniform and int: low
    and high), so a distribution that lies outside the allowed range is refused before anything
    runs; a normal draw that falls outside it fails its variant only, with the ``-p`` message.

    Raises
    ------
    SpecError
        Bad syntax, an unknown distribution, node or parameter, a distribution that does not fit
        the parameter's type, a standard deviation <= 0, low >= high (uniform) or low > high
        (int), a bound out of the parameter's range.
    """
    what = f'--random {text}'
    target_text, sep, rhs = text.partition('=')
    parts = rhs.split(':')
    if not sep or not target_text.strip() or len(parts) != 3:
        raise SpecError(f'{what}: expected {RANDOM_SYNTAX}')
    dist = parts[0].strip()
    if dist not in DISTRIBUTIONS:
        raise SpecError(
            f'{what}: unknown distribution {dist!r}; one of {", ".join(DISTRIBUTIONS)} '
            f'({RANDOM_SYNTAX})'
        )
    target = resolve_target(target_text, node_params, what)
    kind = target.spec.type
    if dist == 'int':
        if kind is not int:
            raise SpecError(
                f'{what}: int draws whole numbers, and {target.name} is '
                f'{_type_words(target.spec)} parameter'
                + ('; use uniform:low:high or normal:mean:sd' if kind is float else '')
            )
        low, high = _whole(parts[1], what, 'low'), _whole(parts[2], what, 'high')
        if low > high:
            raise SpecError(f'{what}: low {low} must not exceed high {high}')
        for bound in (low, high):
            check_value(target, bound, what)
        return RandomSpec(text, target, 'int', low, high)
    if kind is not float:
        raise SpecError(
            f'{what}: {dist} draws real numbers, and {target.name} is '
            f'{_type_words(target.spec)} parameter'
            + ('; use int:low:high' if kind is int else '; list its values in a --grid instead')
        )
    if dist == 'normal':
        mean = _number(parts[1], what, 'the mean')
        sd = _number(parts[2], what, 'the standard deviation')
        if not sd > 0.0:
            raise SpecError(f'{what}: the standard deviation {sd:g} must be > 0')
        check_value(target, mean, what)
        return RandomSpec(text, target, 'normal', mean, sd)
    low, high = _number(parts[1], what, 'low'), _number(parts[2], what, 'high')
    if not low < high:
        raise SpecError(f'{what}: low {low:g} must be below high {high:g}')
    for bound in (low, high):
        check_value(target, bound, what)
    return RandomSpec(text, target, 'uniform', low, high)


def translate_override(text: str) -> str:
    """A ``-p`` override with a short node name written as ``load_scenario`` takes it.

    ``plant:`` and ``road:`` become the node's name, ``shared:`` no node (every node that
    declares the parameter); any other text is returned unchanged (``load_scenario`` judges it).
    """
    target, sep, raw = text.partition(':=')
    node, colon, name = target.rpartition(':')
    if not sep or not colon or node.strip() not in NODE_ALIASES:
        return text
    full = NODE_ALIASES[node.strip()]
    return f'{name}:={raw}' if full is None else f'{full}:{name}:={raw}'
