"""What ``suspension-tune`` is asked: the tuned parameters, the objective and the constraints.

Three small grammars, each parsed and checked here so that a typo is one actionable error
(:class:`TuningError`, exit status 2 in the command) before any simulation runs:

- a tuned parameter ``NODE:NAME=LOWER:UPPER`` (``controller:skyhook_gain_n_s_per_m=0:6000``):
  NODE one of :data:`TUNABLE_GROUPS` (the models the offline loop builds), NAME a float parameter
  of that node's model group, the bounds finite, LOWER < UPPER and inside the parameter's own
  range;
- an objective term ``[WEIGHT*]KEY`` (``wk_rms_m_s2``, ``0.5*dynamic_tire_load_ratio``): KEY a
  numeric metric of the quarter-car registry (:data:`~suspension_ros.metrics.registry.METRICS`);
  the objective is the weighted sum of its terms, minimised;
- a constraint ``KEY<=BOUND`` or ``KEY>=BOUND`` (``max_suspension_travel_m<=0.08``), KEY as above.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.controllers.params import ControllerParams
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.names import (
    ACTUATOR_NODE,
    CONTROLLER_NODE,
    PLANT_NODE,
    ROAD_GENERATOR_NODE,
)
from suspension_ros.core.parameters import ParamSpec, specs_of
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.metrics.registry import HIGHER, LOWER, METRICS

__all__ = [
    'AGGREGATES',
    'DEFAULT_OBJECTIVE',
    'FEASIBILITY_TOLERANCE',
    'TUNABLE_GROUPS',
    'Constraint',
    'ObjectiveTerm',
    'TunedParam',
    'TuningError',
    'parse_constraint',
    'parse_objective_term',
    'parse_tuned_param',
]

#: How the per-road values become one number: the mean over the roads or the worst (max).
AGGREGATES = ('mean', 'max')

#: The default objective: the Wk-weighted r.m.s. body acceleration a_w (ISO 2631-1, clause 6.3.1).
DEFAULT_OBJECTIVE = 'wk_rms_m_s2'

#: A constraint counts as met within this fraction of its scale (the bound's magnitude, see
#: :attr:`Constraint.scale`): SLSQP ends on an active constraint to within its own tolerance, not
#: exactly on it.
FEASIBILITY_TOLERANCE = 1e-6

#: Node -> the model group whose parameters can be tuned: what the offline loop builds from the
#: scenario (core/closed_loop.py: controller, actuator, plant). The road is what a tuning runs
#: over, not a design parameter, and the nodes' fail-safe, diagnostics and record groups do not
#: act in the offline loop.
TUNABLE_GROUPS: dict[str, type] = {
    CONTROLLER_NODE: ControllerParams,
    ACTUATOR_NODE: ActuatorParams,
    PLANT_NODE: QuarterCarParams,
}


class TuningError(SuspensionError):
    """A tuning request that cannot run as given; the message says what to change."""


@dataclass(frozen=True)
class TunedParam:
    """One tuned parameter and its search bounds.

    Attributes
    ----------
    node : str
        The node that declares it (``controller``).
    name : str
        The parameter (``skyhook_gain_n_s_per_m``).
    lower, upper : float
        Search bounds, in the parameter's unit (``unit``), lower < upper.
    unit : str
        The parameter's unit, from its declaration.
    """

    node: str
    name: str
    lower: float
    upper: float
    unit: str = '-'

    @property
    def label(self) -> str:
        """``node:name``, as in the overrides."""
        return f'{self.node}:{self.name}'

    def override(self, value: float) -> str:
        """The ``node:name:=value`` override that sets it (``load_scenario``'s overrides).

        ``repr`` of a float round-trips exactly and always reads back as a double (``3000.0``,
        ``1e-05``), as a ROS 2 float parameter needs.
        """
        return f'{self.node}:{self.name}:={float(value)!r}'


@dataclass(frozen=True)
class ObjectiveTerm:
    """``weight * metric``, one term of the objective's weighted sum."""

    key: str
    weight: float = 1.0

    @property
    def text(self) -> str:
        """The term as written: ``key`` or ``weight*key``."""
        return self.key if self.weight == 1.0 else f'{self.weight:g}*{self.key}'


@dataclass(frozen=True)
class Constraint:
    """``metric <= bound`` or ``metric >= bound``, to hold on every road.

    Attributes
    ----------
    key : str
        A metric key of the registry.
    op : str
        ``'<='`` or ``'>='``.
    bound : float
        In the metric's unit.
    """

    key: str
    op: str
    bound: float

    @property
    def text(self) -> str:
        """The constraint as written: ``key<=bound``."""
        return f'{self.key}{self.op}{self.bound:g}'

    @property
    def scale(self) -> float:
        """The value constraints are divided by: ``|bound|``, or 1 for a bound of 0.

        Scaled, every constraint's violation is relative to its bound, so that violations of a
        travel in m and a force in N add up sensibly (the feasibility rule of the global search
        compares their sums).
        """
        return abs(self.bound) if self.bound != 0.0 else 1.0

    def satisfied(self, value: float) -> bool:
        """Whether ``value`` meets the constraint (NaN never does).

        Within :data:`FEASIBILITY_TOLERANCE` of its scale.
        """
        slack = FEASIBILITY_TOLERANCE * self.scale
        if self.op == '<=':
            return bool(value <= self.bound + slack)
        return bool(value >= self.bound - slack)


_NUMBER = r'[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?'


def _number(text: str, what: str, given: str) -> float:
    if not re.fullmatch(_NUMBER, text.strip()):
        raise TuningError(f'{given}: {what} {text.strip()!r} is not a number')
    value = float(text)
    if not math.isfinite(value):
        raise TuningError(f'{given}: {what} {text.strip()!r} must be finite')
    return value


def _suggest(name: str, candidates: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(candidates), n=3, cutoff=0.5)
    return f'; did you mean {" or ".join(close)}?' if close else ''


def parse_tuned_param(text: str, groups: Mapping[str, type] = TUNABLE_GROUPS) -> TunedParam:
    """Parse and check ``NODE:NAME=LOWER:UPPER``.

    Raises
    ------
    TuningError
        Not of that form; a node that is not tunable (the road generator, an unknown node); a
        name the node's model group does not declare (close names suggested); a parameter that
        is not a float, or is shared by several nodes; bounds not finite, not increasing, or
        outside the parameter's declared range.
    """
    given = f'--param {text!r}'
    form = 'expected NODE:NAME=LOWER:UPPER, e.g. controller:skyhook_gain_n_s_per_m=0:6000'
    target, eq, bounds = text.partition('=')
    node, colon, name = target.strip().partition(':')
    low_text, colon2, high_text = bounds.partition(':')
    if not (eq and colon and colon2 and node and name):
        raise TuningError(f'{given}: {form}')
    if node not in groups:
        if node == ROAD_GENERATOR_NODE:
            why = 'the road is what a tuning runs over, not a design parameter'
        else:
            why = f'unknown node{_suggest(node, groups)}'
        raise TuningError(f'{given}: {why}; tunable nodes: {", ".join(groups)}')
    group = groups[node]
    specs: dict[str, ParamSpec] = {s.name: s for s in specs_of(group)}
    spec = specs.get(name)
    if spec is None:
        raise TuningError(
            f'{given}: {node} declares no parameter {name!r}{_suggest(name, specs)} '
            f'(every parameter: docs/parameters.md, {group.__name__})'
        )
    if spec.type is not float:
        raise TuningError(
            f'{given}: {node}:{name} is not a float parameter ({spec.range_text()}); only float '
            'parameters are tuned'
        )
    if spec.shared:
        raise TuningError(
            f'{given}: {name} is shared by several nodes (set under /**); it is not a design '
            'parameter of one model'
        )
    lower = _number(low_text, 'lower bound', given)
    upper = _number(high_text, 'upper bound', given)
    if not lower < upper:
        raise TuningError(f'{given}: the lower bound {lower:g} must be below the upper {upper:g}')
    lo = -math.inf if spec.min is None else spec.min
    hi = math.inf if spec.max is None else spec.max
    if lower < lo or upper > hi:
        raise TuningError(
            f'{given}: bounds [{lower:g}, {upper:g}] leave the range of {node}:{name}, '
            f'{spec.range_text()} ({spec.description})'
        )
    return TunedParam(node, name, lower, upper, spec.unit)


def _metric_key(key: str, given: str) -> str:
    key = key.strip()
    entry = METRICS.get(key)
    if entry is None:
        raise TuningError(
            f'{given}: {key!r} is not a metric of a quarter-car run{_suggest(key, METRICS)} '
            '(the keys: suspension_ros/metrics/registry.py METRICS, docs/analysis.md)'
        )
    if entry.unit == 'text':
        raise TuningError(f'{given}: {key} is a label, not a number')
    return key


def parse_objective_term(text: str) -> ObjectiveTerm:
    """Parse ``[WEIGHT*]KEY``.

    Raises
    ------
    TuningError
        An unknown or non-numeric metric, a weight that is not a non-zero number, or a weight
        whose sign minimises the wrong way: a positive weight needs a metric where lower is better,
        a negative one a metric where higher is better (metrics without a direction take either).
    """
    given = f'--objective {text!r}'
    weight_text, star, key = text.rpartition('*')
    weight = _number(weight_text, 'weight', given) if star else 1.0
    key = _metric_key(key, given)
    if weight == 0.0:
        raise TuningError(f'{given}: a weight of 0 leaves the term out; drop it instead')
    direction = METRICS[key].direction
    if weight > 0.0 and direction == HIGHER:
        raise TuningError(
            f'{given}: higher {key} is better, so minimising it makes things worse; give a '
            f'negative weight to maximise it (e.g. -1*{key})'
        )
    if weight < 0.0 and direction == LOWER:
        raise TuningError(
            f'{given}: lower {key} is better, so a negative weight maximises what should be '
            'small; give a positive weight'
        )
    return ObjectiveTerm(key, weight)


def parse_constraint(text: str) -> Constraint:
    """Parse ``KEY<=BOUND`` or ``KEY>=BOUND``.

    Raises
    ------
    TuningError
        No ``<=`` or ``>=``, an unknown or non-numeric metric, or a bound that is not a number.
    """
    given = f'--constraint {text!r}'
    found = re.fullmatch(r'\s*([^<>=\s]+)\s*(<=|>=)\s*(\S+)\s*', text)
    if found is None:
        raise TuningError(
            f'{given}: expected KEY<=BOUND or KEY>=BOUND, e.g. max_suspension_travel_m<=0.08'
        )
    key = _metric_key(found.group(1), given)
    return Constraint(key, found.group(2), _number(found.group(3), 'bound', given))
