"""Seed 002 (thesis, improving control of an active air suspension): Tables 4.6-4.8.

RMS body acceleration (eq. 4.1), RMS dynamic tire force and MPTP suspension travel (eq. 4.5) of
the passive and the pressure-controlled air spring, and the improvement (eq. 4.7), beside the
thesis's simulation and experiment columns. Runs: ``config/seed002_air_suspension.yaml`` as is
(pressure control, on/off valves, 50 ms solenoid delay), with the valves shut (passive), with
the proportional valve instead of the on/off pairs, and both valves with the gains that
``suspension-tune`` found (the overlays ``config/seed002_tuned_on_off.yaml`` and
``config/seed002_tuned_proportional.yaml``, read after the scenario; docs/tuning.md). Beside the
thesis's numbers, what each run costs the valves: air taken from the supply, valve openings,
the share of the run a valve is open.
"""

from __future__ import annotations

from dataclasses import dataclass

from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import load_scenario
from suspension_ros.launching.share import config_path
from suspension_ros.metrics.comparison import improvements
from suspension_ros.metrics.ride import full_metrics, ride_metrics
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.reproduction.results import Comparison, SeedResult, Table
from suspension_ros.reproduction.runner import Runner

__all__ = [
    'OVERLAYS',
    'PAPER',
    'RUNS',
    'OtherNumbers',
    'RideNumbers',
    'law_text',
    'other_numbers',
    'ride_numbers',
    'run',
]

SCENARIO = 'seed002_air_suspension.yaml'
TITLE = 'Thesis: Improving Control Mechanism of an Active Air-Suspension System'

RUNS = {
    # Passive: the controller demands nothing and the valves stay shut (the air mass is fixed).
    'passive': ('controller:type:=passive', 'actuator:pneumatic_command_mode:=valve_opening'),
    'active': (),
    'active_proportional': ('actuator:pneumatic_valve_type:=proportional',),
    'tuned': (),
    'tuned_proportional': (),
}
#: The tuned runs' overlays (config/, read after the scenario), written by suspension-tune; the
#: proportional one also sets pneumatic_valve_type (the --set of its tuning).
OVERLAYS = {
    'tuned': 'seed002_tuned_on_off.yaml',
    'tuned_proportional': 'seed002_tuned_proportional.yaml',
}
RUN_NAMES = {
    'passive': 'passive (valves shut)',
    'active': 'pressure control, on/off valves, 50 ms (the file)',
    'active_proportional': 'pressure control, proportional valve, 50 ms',
    'tuned': 'pressure control, on/off valves, 50 ms, tuned',
    'tuned_proportional': 'pressure control, proportional valve, 50 ms, tuned',
}
#: The active runs, each with a row per number beside the thesis's active column.
ACTIVE = ('active', 'active_proportional', 'tuned', 'tuned_proportional')

#: Tables 4.6-4.8: metric -> column -> (passive, active, improvement %).
PAPER: dict[str, dict[str, tuple[float, float, float]]] = {
    'body_acceleration': {
        'simulation': (0.625, 0.513, 17.92),
        'experiment': (0.782, 0.692, 11.51),
    },
    'tire_force': {'simulation': (672.7, 618.2, 8.1), 'experiment': (757.5, 734.5, 3.04)},
    'travel': {'simulation': (0.0396, 0.0317, 19.95), 'experiment': (0.067, 0.059, 11.94)},
}
METRICS = {
    'body_acceleration': ('RMS body acceleration', 'm/s^2', 'Table 4.6'),
    'tire_force': ('RMS dynamic tire force', 'N', 'Table 4.7'),
    'travel': ('MPTP suspension travel', 'm', 'Table 4.8'),
}
#: The metric registry key of each number (what ride_metrics computes it as).
REGISTRY_KEYS = {
    'body_acceleration': 'rms_body_acceleration_m_s2',
    'tire_force': 'rms_dynamic_tire_load_n',
    'travel': 'mptp_suspension_travel_m',
}


@dataclass(frozen=True)
class RideNumbers:
    """The three numbers of Tables 4.6-4.8 for one run (SI units)."""

    body_acceleration: float
    tire_force: float
    travel: float


def ride_numbers(record: RunRecord) -> RideNumbers:
    """RMS a_s (m/s^2), RMS (F_t - W) (N) and MPTP of z_s - z_u (m) over the whole run."""
    metrics = ride_metrics(record)
    return RideNumbers(**{field: metrics[key] for field, key in REGISTRY_KEYS.items()})


#: The metric registry key of each of the other numbers (full_metrics; the valve costs from the
#: actuator's channels).
OTHER_KEYS = {
    'wk_rms_m_s2': 'wk_rms_m_s2',
    'air_consumed_kg': 'air_consumed_kg',
    'valve_openings': 'valve_opening_count',
    'valve_open_fraction': 'valve_open_fraction',
}


@dataclass(frozen=True)
class OtherNumbers:
    """What the thesis does not give for a run (SI units; NaN where the record lacks it).

    The ISO 2631-1 Wk-weighted a_w (m/s^2), and what the run costs the valves: air taken from
    the supply (kg), valve openings (-), the share of the run a valve is open (-).
    """

    wk_rms_m_s2: float
    air_consumed_kg: float
    valve_openings: float
    valve_open_fraction: float


def other_numbers(record: RunRecord) -> OtherNumbers:
    """a_w and the valve costs of one run over the whole run (:class:`OtherNumbers`)."""
    metrics = full_metrics(record)
    return OtherNumbers(
        **{field: float(metrics.get(key, float('nan'))) for field, key in OTHER_KEYS.items()}
    )


def run(runner: Runner, duration_s: float | None = None) -> SeedResult:
    """The seed 002 reproduction: five runs, their Table 4.6-4.8 numbers beside the thesis's."""
    extra = [] if duration_s is None else [f'duration_s:={float(duration_s)!r}']
    numbers: dict[str, RideNumbers] = {}
    others: dict[str, OtherNumbers] = {}
    for key, ov in RUNS.items():
        record = runner.record(SCENARIO, list(ov) + extra, f'seed002 {key}', OVERLAYS.get(key))
        numbers[key] = ride_numbers(record)
        others[key] = other_numbers(record)
    return _result(numbers, others, {key: law_text(key) for key in ACTIVE})


#: The law's parameters shown in the notes: (node, name, symbol, unit).
LAW_PARAMETERS = (
    ('controller', 'pressure_control_skyhook_n_s_per_m', 'c_sky', 'N*s/m'),
    ('controller', 'pressure_control_stiffness_n_per_m', 'k_keep', 'N/m'),
    ('controller', 'pressure_control_damping_n_s_per_m', 'c_cancel', 'N*s/m'),
)


def law_text(key: str) -> str:
    """The pressure law and valve parameters of run ``key``, as read from its files."""
    files = [config_path(SCENARIO)] + ([config_path(OVERLAYS[key])] if key in OVERLAYS else [])
    values = load_scenario(files, overrides=list(RUNS[key]), node_params=NODE_PARAMS).values
    law = [
        f'{symbol} {values[node][name]:.4g} {unit}' for node, name, symbol, unit in LAW_PARAMETERS
    ]
    a = values['actuator']
    if a['pneumatic_valve_type'] == 'on_off':
        law.append(
            f'on/off rates {a["pneumatic_on_off_low_rate_n_per_s"]:.4g} and '
            f'{a["pneumatic_on_off_high_rate_n_per_s"]:.4g} N/s'
        )
    else:
        law.append(f'proportional band {a["pneumatic_proportional_band_n"]:.4g} N')
    return ', '.join(law)


COLUMN_NOTE = {
    'simulation': (
        "The thesis's simulation column. Its hump and noise are not given (ours: a 50 mm x 3.7 m "
        'circular hump at 6 m/s plus 1 mm RMS noise), nor its window (its Fig. 4.5 shows 1400 ms; '
        'ours is the whole 6 s run with 1 s at rest first), nor the air-spring area; RMS values '
        'scale with all three.'
    ),
    'experiment': (
        "The thesis's rig measurement (Table 4.3 gives 20-47 % between its own simulation and "
        'experiment, eq. 4.6): a rig with friction, hoses and sensor noise we do not model; this '
        'row is context, not a check.'
    ),
}

METRIC_NOTE = {
    'body_acceleration': '',
    'tire_force': (
        " The thesis's 672.7 N (simulation) is 25 % of the 2705 N static load, ours about 9 %: "
        'its road must have been much rougher than our 1 mm noise; compare the improvement rows '
        'instead.'
    ),
    'travel': (
        ' MPTP is a single extreme pair, so it follows the hump height (ours 50 mm) closely.'
    ),
}


def _result(
    n: dict[str, RideNumbers], other: dict[str, OtherNumbers], laws: dict[str, str]
) -> SeedResult:
    comparisons: list[Comparison] = []
    for metric, (name, unit, table) in METRICS.items():
        passive = getattr(n['passive'], metric)
        for column in ('simulation', 'experiment'):
            p_pass, p_act, p_imp = PAPER[metric][column]
            comparisons.append(
                Comparison(
                    f'{name}, passive ({column})',
                    unit,
                    f'{table}, {column}',
                    p_pass,
                    passive,
                    COLUMN_NOTE[column] + METRIC_NOTE[metric],
                )
            )
            for key in ACTIVE:
                value = getattr(n[key], metric)
                comparisons.append(
                    Comparison(
                        f'{name}, {RUN_NAMES[key]} ({column})',
                        unit,
                        f'{table}, {column}',
                        p_act,
                        value,
                        COLUMN_NOTE[column] + METRIC_NOTE[metric],
                    )
                )
                comparisons.append(
                    Comparison(
                        f'{name}: improvement, {RUN_NAMES[key]} ({column})',
                        '%',
                        f'{table}, {column}; eq. 4.7',
                        p_imp,
                        _improvement(n, key, metric),
                        _improvement_note(key, _improvement(n, key, metric)),
                    )
                )
    rows = tuple(
        (
            RUN_NAMES[k],
            f'{v.body_acceleration:.3f}',
            f'{v.tire_force:.1f}',
            f'{v.travel:.4f}',
            f'{other[k].wk_rms_m_s2:.3f}',
            f'{other[k].air_consumed_kg * 1e3:.2f}',
            f'{other[k].valve_openings:.0f}',
            f'{other[k].valve_open_fraction * 100:.1f}',
        )
        for k, v in n.items()
    )
    ours = Table(
        'Our runs (6 s)',
        (
            'run',
            'RMS a_s (m/s^2)',
            'RMS F_t - W (N)',
            'MPTP z_s - z_u (m)',
            'a_w, Wk (m/s^2)',
            'air used (g)',
            'valve openings',
            'valve open (% of the run)',
        ),
        rows,
    )
    notes = (
        'Improvement is eq. 4.7 with the sign kept: (passive - active) / passive * 100, '
        'positive = better. The thesis prints magnitudes only; a negative value of ours means the '
        'active run is worse.',
        "The air spring comes from the thesis's Firestone datasheet (62 cm^2, 1547 cm^3) with "
        "n = 1.34 chosen to give Table 3.1's 16 kN/m; the thesis never states the area it "
        'simulated (config/seed002_air_suspension.yaml).',
        "Our pressure law keeps a spring rate and adds skyhook damping (the thesis's eq. 3.14 "
        "holds the body still and leaves it without a restoring force). The file's gains "
        f'({laws["active"]}) are not tuned; the tuned runs read the overlays '
        f'config/{OVERLAYS["tuned"]} ({laws["tuned"]}) and '
        f'config/{OVERLAYS["tuned_proportional"]} ({laws["tuned_proportional"]}), which '
        'suspension-tune chose for the lowest RMS body '
        'acceleration with the RMS tire force and the MPTP travel at most passive\'s '
        '(docs/tuning.md, "The seeds, tuned").',
        _reachable(n, other),
        'Air used is the air taken from the supply (the integral of the inflow); a valve opening '
        'is a step at which a valve opens after a step with every valve shut (each a switching '
        'cycle of a solenoid; docs/analysis.md). Passive keeps the valves shut.',
    )
    return SeedResult('002', TITLE, f'config/{SCENARIO}', tuple(comparisons), (ours,), notes)


def _improvement(n: dict[str, RideNumbers], key: str, metric: str) -> float:
    """Eq. 4.7 with the sign kept, %, of run ``key`` over passive in ``metric``."""
    rk = REGISTRY_KEYS[metric]
    value, passive = getattr(n[key], metric), getattr(n['passive'], metric)
    return improvements({rk: value}, {rk: passive})[rk]


def _reachable(n: dict[str, RideNumbers], other: dict[str, OtherNumbers]) -> str:
    """Whether the thesis's improvements are reached by the tuned runs, and at what cost."""
    parts = []
    for key, untuned in (('tuned', 'active'), ('tuned_proportional', 'active_proportional')):
        gains = ', '.join(
            f'{METRICS[m][0]} {_improvement(n, key, m):+.1f} % '
            f'(thesis {PAPER[m]["simulation"][2]:+.1f} %)'
            for m in METRICS
        )
        reached = [
            METRICS[m][0] for m in METRICS if _improvement(n, key, m) >= PAPER[m]['simulation'][2]
        ]
        verdict = (
            'every simulated improvement of the thesis is reached'
            if len(reached) == len(METRICS)
            else f'reached: {", ".join(reached)}'
            if reached
            else 'none of the simulated improvements of the thesis is reached'
        )
        t, u, p = other[key], other[untuned], other['passive']
        parts.append(
            f'{RUN_NAMES[key]}: {gains}; {verdict}. It costs {t.air_consumed_kg * 1e3:.2f} g of '
            f'air over the run ({u.air_consumed_kg * 1e3:.2f} g untuned), valve openings '
            f'{t.valve_openings:.0f} ({u.valve_openings:.0f} untuned), valves open '
            f'{t.valve_open_fraction * 100:.1f} % of the run '
            f'({u.valve_open_fraction * 100:.1f} % untuned); the ISO 2631-1 a_w moves from '
            f'{p.wk_rms_m_s2:.3f} m/s^2 (passive) to {t.wk_rms_m_s2:.3f} m/s^2'
        )
    return 'Tuned, over our hump and noise: ' + '. '.join(parts) + '.'


def _improvement_note(key: str, improvement: float) -> str:
    if key == 'active':
        text = (
            'With the 50 ms solenoid delay and binary (on/off) orders the air mass corrections '
            'arrive late, in part after the motion they answer has reversed.'
        )
    elif key == 'active_proportional':
        text = (
            'A proportional valve meters the flow instead of switching it, which reduces the '
            'overshoot of each order.'
        )
    else:
        text = (
            f'Gains tuned by suspension-tune (config/{OVERLAYS[key]}): the lowest RMS body '
            'acceleration with the RMS tire force and the MPTP travel held at or below passive.'
        )
    if improvement < 0.0:
        text += ' Ours is worse than passive here.'
    return text
