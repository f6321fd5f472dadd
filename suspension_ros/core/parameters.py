"""Parameter schema: one declaration serves YAML validation offline and ROS parameter descriptors.

Every parameter group is a frozen dataclass whose fields are declared with :func:`param`. The
field metadata holds a :class:`ParamSpec` (type, unit, range, description), which

- :func:`validate_value` uses to check a value read from a scenario file or an override, and
- the node shells turn into ``rcl_interfaces`` ParameterDescriptors (``nodes/parameters.py``),
  every one read-only: a value takes effect at start only, where it is validated
  (docs/parameters.md says why).

Types follow ROS 2 parameter rules, not Python's: an integer literal such as ``3`` is *not*
accepted for a float parameter, because a ROS node declared with a float default rejects it at
declare time; the error says to write ``3.0``. Keeping the offline loader as strict as the nodes
means a file that runs offline also starts the node graph. The same holds for arrays: a double
array is written ``[1.0, 2.0]``; ``[1, 2]`` is an integer array to ROS 2 and is rejected with that
hint.

Most groups are flat: one :func:`param` field per parameter. A group that is not, such as the
full car's (:class:`~suspension_ros.core.plant.full_car_params.FullCarParams`, whose axles are
nested groups written as dotted names ``front.damping_n_s_per_m``, as ROS 2 reads a nested
mapping of a params file), states its parameters itself through the hooks of
:class:`ParamGroupHooks`; :func:`specs_of`, :func:`build`, :func:`values_of` and
:func:`refusal_of` use them, so the loader, the node shells and the parameter reference need no
case of their own. A spec may be *optional* (:attr:`ParamSpec.optional`): declared without a
value, unset meaning what its description says (the full car's per-corner overrides).
"""

from __future__ import annotations

import array
import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any, Mapping, Protocol, TypeVar

from suspension_ros.core.errors import ParameterError

ParamValue = float | int | bool | str | tuple[str, ...] | tuple[float, ...]

T = TypeVar('T')


class FloatArray:
    """Type marker of a double-array parameter (``ParamSpec.type``); values are tuples of float.

    A separate marker, not ``tuple``, because ``tuple`` already means a string array to every
    consumer of the schema. :func:`param` picks it for a non-empty default tuple of floats. An
    empty default is not allowed for a double array: rclpy infers a parameter's type from its
    default, and an empty list would be declared as a byte array.
    """


@dataclass(frozen=True)
class ParamSpec:
    """Declaration of one parameter.

    Attributes
    ----------
    name : str
        Parameter name as written in YAML (flat, SI unit in the name where it has one).
    type : type
        One of ``float``, ``int``, ``bool``, ``str``, ``tuple`` for a string array, or
        :class:`FloatArray` for a double array.
    default : float | int | bool | str | tuple
        Default value.
    unit : str
        SI unit, ``'-'`` for dimensionless or text values.
    description : str
        One line for users (shown in errors, docs/parameters.md and the ROS descriptor).
    min, max : float | None
        Inclusive bounds for numbers, and for every element of a double array (None: unbounded).
    choices : tuple of str | None
        Allowed values of a text parameter.
    shared : bool
        Several nodes declare it and they must agree (set it under ``/**``).
    optional : bool
        Declared without a value: unset is a valid state, and what it means is in the
        description (a node declares it with its type only, ROS 2's ``declare_parameter(name,
        Parameter.Type.DOUBLE)``). ``default`` then only carries the type (and the value the
        parameter reference shows is "(unset)").
    """

    name: str
    type: type
    default: ParamValue
    unit: str
    description: str
    min: float | None = None
    max: float | None = None
    choices: tuple[str, ...] | None = None
    shared: bool = False
    optional: bool = False

    def range_text(self) -> str:
        """Human-readable allowed range: ``'[0, 1e+05] kg'``, ``'one of passive, skyhook'`` ..."""
        if self.choices is not None:
            return 'one of ' + ', '.join(self.choices)
        if self.type is bool:
            return 'true or false'
        if self.type is str:
            return 'any text'
        if self.type is tuple:
            return 'a list of text'
        lo = '-inf' if self.min is None else f'{self.min:g}'
        hi = 'inf' if self.max is None else f'{self.max:g}'
        unit = '' if self.unit == '-' else f' {self.unit}'
        if self.type is FloatArray:
            if self.min is None and self.max is None:
                return f'a list of floats{unit}'
            return f'a list of floats, each in [{lo}, {hi}]{unit}'
        return f'[{lo}, {hi}]{unit}'


def param(
    default: ParamValue,
    unit: str,
    description: str,
    *,
    min: float | None = None,  # noqa: A002 - mirrors the ROS descriptor field name
    max: float | None = None,  # noqa: A002
    choices: tuple[str, ...] | None = None,
    shared: bool = False,
) -> Any:
    """Declare a dataclass field as a parameter; returns a ``dataclasses.field``.

    The type is the default's: a tuple of str is a string array, a non-empty tuple of float a
    double array (:class:`FloatArray`); write float elements as floats (``(0.0, 1.0)``).
    """
    kind: type = type(default)
    if kind is tuple and default and all(type(v) is float for v in default):
        kind = FloatArray
    elif kind is tuple and any(type(v) is not str for v in default):
        raise TypeError(
            f'param({default!r}): an array default must hold only str (string array) or only '
            'float (double array, non-empty; write 1.0, not 1)'
        )
    spec = ParamSpec(
        name='',
        type=kind,
        default=default,
        unit=unit,
        description=description,
        min=min,
        max=max,
        choices=choices,
        shared=shared,
    )
    return dataclasses.field(default=default, metadata={'spec': spec})


class ParamGroupHooks(Protocol):
    """What a parameter group that is not a flat dataclass of :func:`param` fields provides.

    :func:`specs_of`, :func:`build`, :func:`values_of` and :func:`refusal_of` call these when
    the group class defines them (all four together); a flat group needs none.
    """

    @classmethod
    def param_specs(cls) -> tuple[ParamSpec, ...]:
        """Every parameter of the group, names as ROS 2 sees them (dotted for nested groups)."""
        ...

    @classmethod
    def from_param_values(cls, values: Mapping[str, Any], where: str) -> Any:
        """Validate ``values`` (parameter name -> value, a subset) and build the group."""
        ...

    def param_values(self) -> dict[str, ParamValue]:
        """The group's values by parameter name (unset optional parameters left out)."""
        ...

    @classmethod
    def param_refusal(cls, name: str) -> str | None:
        """Why ``name`` is refused (a name the group reserves but does not take), else None."""
        ...


@functools.cache
def specs_of(cls: type) -> tuple[ParamSpec, ...]:
    """The :class:`ParamSpec` of every parameter of a group, names filled in.

    A flat group: one per :func:`param` field. A group with hooks (:class:`ParamGroupHooks`):
    its ``param_specs()``. Cached per class (the specs are frozen and a class's fields do not
    change): a scenario load asks for them thousands of times, and building them again was
    most of its time (a study loads one scenario per variant).
    """
    hook = getattr(cls, 'param_specs', None)
    if hook is not None:
        return tuple(hook())
    return tuple(
        dataclasses.replace(f.metadata['spec'], name=f.name)
        for f in dataclasses.fields(cls)
        if 'spec' in f.metadata
    )


def values_of(group: Any) -> dict[str, ParamValue]:
    """A built group's values by parameter name (what a node holds; unset optional ones left out).

    A flat group: every field; a group with hooks: its ``param_values()``.
    """
    hook = getattr(group, 'param_values', None)
    if hook is not None:
        return dict(hook())
    return {s.name: getattr(group, s.name) for s in specs_of(type(group))}


def refusal_of(cls: type, name: str) -> str | None:
    """Why group ``cls`` refuses the parameter ``name`` (its ``param_refusal`` hook), or None.

    A refused name is one the group reserves and must not be given, such as the sprung mass of
    a full-car corner: a scenario that sets it is an error, not an unknown key, because the value
    would be silently unused.
    """
    hook = getattr(cls, 'param_refusal', None)
    return None if hook is None else hook(name)


def _type_name(t: type) -> str:
    return {
        float: 'double',
        int: 'integer',
        bool: 'bool',
        str: 'string',
        tuple: 'string array',
        FloatArray: 'double array',
    }[t]


def _validate_float_array(spec: ParamSpec, value: Any, prefix: str) -> tuple[float, ...]:
    """A list of floats, each finite and within [min, max]; ints rejected as ROS 2 does."""
    allowed = f'allowed: {spec.range_text()} ({spec.description})'
    if not isinstance(value, (list, tuple, array.array)):
        raise ParameterError(
            f'{prefix}: expected a double array, got {_article(_type_name_of(value))}; '
            f'write a list such as [0.0, 1.0]; {allowed}'
        )
    items = list(value)
    bad = [v for v in items if type(v) is not float]
    if bad:
        hint = ''
        if all(type(v) in (int, float) for v in items):
            ints = ', '.join(str(v) for v in bad)
            hint = (
                f' (write every element with a decimal point, e.g. {bad[0]}.0: ROS 2 reads '
                f'{ints} as integers, and a list with an integer is not a double array)'
            )
        raise ParameterError(
            f'{prefix}: expected a double array (a list of floats){hint}; {allowed}'
        )
    for i, v in enumerate(items):
        if not math.isfinite(v):
            raise ParameterError(f'{prefix}: element {i} = {v!r} must be finite; {allowed}')
        if (spec.min is not None and v < spec.min) or (spec.max is not None and v > spec.max):
            raise ParameterError(f'{prefix}: element {i} = {v!r} out of range; {allowed}')
    return tuple(items)


def validate_value(spec: ParamSpec, value: Any, where: str) -> ParamValue:
    """Check one value against its spec and return it (ints widened only where ROS would).

    Parameters
    ----------
    spec : ParamSpec
        The declaration.
    value : Any
        The value as parsed from YAML.
    where : str
        Context for the message, e.g. ``'config/bump.yaml: quarter_car_plant'``.

    Raises
    ------
    ParameterError
        Wrong type, out of range, not one of the choices, or not finite.
    """
    prefix = f'{where}: {spec.name} = {value!r}'
    expected = spec.type
    if expected is FloatArray:
        return _validate_float_array(spec, value, prefix)
    if (
        expected is tuple
        and isinstance(value, (list, tuple))
        and all(type(v) is str for v in value)
    ):
        return tuple(value)
    # bool is a subclass of int in Python but a distinct ROS parameter type.
    actual_ok = type(value) is expected
    if not actual_ok:
        hint = ''
        if expected is float and type(value) is int:
            hint = f' (write {value}.0: ROS 2 reads {value} as an integer)'
        raise ParameterError(
            f'{prefix}: expected {_article(_type_name(expected))}, '
            f'got {_article(_type_name_of(value))}{hint}; '
            f'allowed: {spec.range_text()} ({spec.description})'
        )
    if expected is float and not math.isfinite(value):
        raise ParameterError(f'{prefix}: must be finite; allowed: {spec.range_text()}')
    if expected in (float, int):
        if (spec.min is not None and value < spec.min) or (
            spec.max is not None and value > spec.max
        ):
            raise ParameterError(
                f'{prefix}: out of range; allowed: {spec.range_text()} ({spec.description})'
            )
    if spec.choices is not None and value not in spec.choices:
        raise ParameterError(f'{prefix}: not allowed; allowed: {spec.range_text()}')
    return value


def _article(word: str) -> str:
    return ('an ' if word[0] in 'aeiou' else 'a ') + word


def _type_name_of(value: Any) -> str:
    for t in (bool, int, float, str, tuple):
        if type(value) is t:
            return _type_name(t)
    return type(value).__name__


def build(cls: type[T], values: Mapping[str, Any], where: str) -> T:
    """Validate ``values`` (a subset of the fields); build ``cls``, defaults for the rest.

    A group with hooks (:class:`ParamGroupHooks`) builds itself: ``cls.from_param_values``.
    """
    hook = getattr(cls, 'from_param_values', None)
    if hook is not None:
        return hook(values, where)
    checked = {}
    for spec in specs_of(cls):
        if spec.name in values:
            checked[spec.name] = validate_value(spec, values[spec.name], where)
    instance = cls(**checked)
    check = getattr(instance, 'check', None)
    if check is not None:
        check(where)
    return instance
