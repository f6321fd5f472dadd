"""Seed 003 (truck active suspension, auxiliary hydraulic cylinder): Tables 1-2 and section 4.

The 17.5 cm step of section 4 (Fig. 10-11), passive vs PID. From the body displacement: the peaks
A_1..A_3 (Table 1; the seed's A_i are the body position at the i-th extremum, printed negative: its
z axis points down), the damping time and the damping ratio by logarithmic decrement; from the body
acceleration the first two peaks a_1, a_2 (Table 2) and their average reduction. Definitions left
open by the seed are those of ``metrics/transients.py`` (docs/analysis.md): peaks about the final
value, settling band 5 % of the step, decrement over every peak after the step above 1 % of the
first. Besides the seed's PID gains, the PID with the gains ``suspension-tune`` chose for the
lowest peak body acceleration (the overlay ``config/seed003_tuned_pid.yaml``, read after the
scenario; docs/tuning.md), and what each run costs: oil from the supply, actuator force and
power.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ros.core.actuators.hydraulic import HydraulicCylinder
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import load_scenario
from suspension_ros.launching.share import config_path
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.metrics.transients import (
    Peaks,
    damping_ratio_from_decrement,
    find_peaks_about,
    log_decrement,
    settling_time_s,
)
from suspension_ros.reproduction.results import Comparison, SeedResult, Table
from suspension_ros.reproduction.runner import Runner

__all__ = [
    'OVERLAYS',
    'PAPER',
    'PAPER_SCALARS',
    'RUNS',
    'StepResponse',
    'pid_gains',
    'reduction_percent',
    'run',
    'step_response',
]

#: Seed 003 section 4: the 17.5 cm step input, m.
STEP_HEIGHT_M = 0.175
TITLE = (
    'Research on Truck Active Suspension Systems Effectiveness with Auxiliary Hydraulic Cylinders'
)

#: key -> (label, scenario, overrides, key of its passive baseline)
RUNS = {
    'passive': (
        'passive (F_a = 0)',
        'seed003_hydraulic_truck.yaml',
        ('actuator:type:=ideal', 'controller:type:=passive'),
        'passive',
    ),
    'cylinder': (
        'PID on the spool + hydraulic cylinder',
        'seed003_hydraulic_truck.yaml',
        (),
        'passive',
    ),
    'passive_fast': (
        'passive (F_a = 0), 10 ms step',
        'pid_seed003_like.yaml',
        ('controller:type:=passive',),
        'passive_fast',
    ),
    'force_pid': (
        'force PID + ideal actuator, 10 ms step',
        'pid_seed003_like.yaml',
        (),
        'passive_fast',
    ),
    'tuned': (
        'PID on the spool + hydraulic cylinder, tuned gains',
        'seed003_hydraulic_truck.yaml',
        (),
        'passive',
    ),
}
#: The tuned run's overlay (config/, read after the scenario), written by suspension-tune.
OVERLAYS = {'tuned': 'seed003_tuned_pid.yaml'}
#: The active runs, each with rows beside the seed's active numbers.
ACTIVE = ('cylinder', 'force_pid', 'tuned')
#: The PID gains shown in the notes: (name, symbol).
PID_GAINS = (('pid_kp_n_per_m', 'k_P'), ('pid_ki_n_per_m_s', 'k_I'), ('pid_kd_n_s_per_m', 'k_D'))
#: The registry keys of the costs and of the tuned objective (full_metrics of the whole run).
COST_KEYS = (
    'peak_body_acceleration_m_s2',
    'max_suspension_travel_m',
    'rms_dynamic_tire_load_n',
    'oil_consumed_m3',
    'rms_actuator_force_n',
    'peak_actuator_force_n',
    'peak_actuator_power_w',
)

#: The seed's series, displacements and accelerations as magnitudes in SI units.
PAPER: dict[str, tuple[float, ...]] = {
    # Table 1: A_i, mm -> m (printed negative: the seed's z points down).
    'A_passive': (0.2631, 0.1367, 0.1930),
    'A_active': (0.2191, 0.1559, 0.1831),
    'A_reduction_percent': (16.7, 14.0, 5.1),
    # Table 2: a_i, m/s^2 (printed -10.02, 4.01 passive; -5.49, 0.89 active).
    'a_passive': (10.02, 4.01),
    'a_active': (5.49, 0.89),
    'a_reduction_percent': (45.2, 77.8),
}
#: The seed's single numbers (Table 2, section 4 text and abstract), SI units.
PAPER_SCALARS: dict[str, float] = {
    'a_average_reduction_percent': 61.5,  # Table 2, %
    'damping_time_passive_s': 1.63,  # section 4; the abstract says 1.61 s
    'damping_time_active_s': 0.92,
    'damping_ratio_passive': 0.260,
    'damping_ratio_active': 0.245,
}


def reduction_percent(active: float, passive: float) -> float:
    """The seed's reduction ratio ``|A_passive - A_active| / |A_passive| * 100``, % (Tables 1-2).

    A magnitude, as the seed computes it: its Table 1 row 2 is an increase of the body position
    (155.9 vs 136.7 mm) printed as a 14.0 % reduction. NaN when either value is NaN.
    """
    if math.isnan(active) or math.isnan(passive) or passive == 0.0:
        return float('nan')
    return abs(abs(passive) - abs(active)) / abs(passive) * 100.0


@dataclass(frozen=True)
class StepResponse:
    """Transient numbers of one step run (SI units); NaN where a peak does not exist."""

    #: Body position at the first three extrema after the step, m.
    peaks_m: tuple[float, float, float]
    #: Magnitudes of the first two body-acceleration peaks, m/s^2.
    acceleration_peaks_m_s2: tuple[float, float]
    #: Time from the step until the body stays within 5 % of the step height, s.
    damping_time_s: float
    #: Damping ratio by logarithmic decrement of the body-displacement peaks, -.
    damping_ratio: float


def step_response(
    record: RunRecord, step_height_m: float, step_start_s: float, step_end_s: float
) -> StepResponse:
    """Peaks, damping time and log-decrement damping ratio of a body response to a road step.

    Parameters
    ----------
    record : RunRecord
        The run, shape (N,) channels.
    step_height_m : float
        Road step height, m (the settled body position).
    step_start_s, step_end_s : float
        Start and end of the road's rise, s; peaks before ``step_end_s`` belong to the rise itself.
    """
    t = record.time_s
    z = record.sprung_position_m
    pk = find_peaks_about(z, t, reference=step_height_m, min_fraction=0.01)
    after = pk.time_s > step_end_s
    amp = pk.amplitude[after]
    peaks = tuple(
        float(step_height_m + amp[i]) if i < amp.size else float('nan') for i in range(3)
    )
    # The half-cycle before step_end_s is the rise itself, not an oscillation: the decrement
    # leaves it out.
    zeta = damping_ratio_from_decrement(log_decrement(Peaks(amp, pk.time_s[after], pk.reference)))
    acc = find_peaks_about(record.body_acceleration_m_s2, t, reference=0.0, min_fraction=0.05)
    a_after = np.abs(acc.amplitude[acc.time_s >= step_start_s])
    accel = tuple(float(a_after[i]) if i < a_after.size else float('nan') for i in range(2))
    settle = settling_time_s(
        z, t, reference=step_height_m, band=0.05 * step_height_m, t_event_s=step_start_s
    )
    return StepResponse(peaks, accel, settle, zeta)  # type: ignore[arg-type]


def run(runner: Runner, duration_s: float | None = None) -> SeedResult:
    """The seed 003 reproduction: five step runs and the numbers of Tables 1-2 and section 4."""
    extra = [] if duration_s is None else [f'duration_s:={float(duration_s)!r}']
    out: dict[str, StepResponse] = {}
    costs: dict[str, dict[str, float]] = {}
    for key, (_, scenario, overrides, _) in RUNS.items():
        ov = list(overrides) + extra
        road = load_scenario(config_path(scenario), overrides=ov).road
        record = runner.record(scenario, ov, f'seed003 {key}', OVERLAYS.get(key))
        out[key] = step_response(
            record,
            road.step_height_m,
            road.start_time_s,
            road.start_time_s + road.step_rise_time_s,
        )
        metrics = full_metrics(record)
        costs[key] = {k: float(metrics.get(k, float('nan'))) for k in COST_KEYS}
    return _result(out, costs, {key: pid_gains(key) for key in ('cylinder', 'tuned')})


def pid_gains(key: str) -> tuple[float, float, float]:
    """k_P, k_I, k_D of run ``key`` as read from its files (m of spool per m, m*s, m/s)."""
    _, scenario, overrides, _ = RUNS[key]
    files = [config_path(scenario)] + ([config_path(OVERLAYS[key])] if key in OVERLAYS else [])
    c = load_scenario(files, overrides=list(overrides)).values['controller']
    return (float(c[PID_GAINS[0][0]]), float(c[PID_GAINS[1][0]]), float(c[PID_GAINS[2][0]]))


EXPLAIN = {
    'passive_peaks': (
        'Passive truck of section 2 with C and C_L swapped (as printed the truck would sit 51 cm '
        'deep in its '
        'tire; config/seed003_hydraulic_truck.yaml) and K, K_L read as N*s/m: the peaks agree '
        'within a few %, '
        'the check that the swap is right. Our linear damper stands in for the measured curve of '
        'Fig. 6-7.'
    ),
    'cylinder': (
        'Bulk modulus, valve size, spool lag and the piston bypass are ours (the seed gives '
        'none); the PID gains '
        "are the seed's, read as metres of spool per metre of error. Most of our gain comes from "
        "the bypass "
        'damping, not from the PID.'
    ),
    'force_pid': (
        "Our force gains on the ideal actuator with a 20 ms lag (config/pid_seed003_like.yaml): "
        "the seed's gains "
        'drive a valve and cannot be converted to a force without the flow scale of eq. 5, which '
        'it does not give.'
    ),
    'tuned': (
        "The seed's PID on the spool with the gains suspension-tune chose for the lowest peak "
        "body acceleration, the travel at most passive's (config/seed003_tuned_pid.yaml, "
        'docs/tuning.md); bulk modulus, valve, spool lag and bypass as in the row with the '
        "seed's gains."
    ),
}


def _result(
    r: dict[str, StepResponse],
    costs: dict[str, dict[str, float]],
    gains: dict[str, tuple[float, float, float]],
) -> SeedResult:
    c: list[Comparison] = []
    for i in range(3):
        c.append(
            Comparison(
                f'passive: A_{i + 1} (body position at extremum {i + 1})',
                'm',
                'Table 1',
                PAPER['A_passive'][i],
                r['passive'].peaks_m[i],
                EXPLAIN['passive_peaks'],
            )
        )
    for key in ACTIVE:
        label, _, _, base = RUNS[key]
        for i in range(3):
            ours = r[key].peaks_m[i]
            note = EXPLAIN[key] + (
                ' Ours has no such peak above 1 % of the first: the response is better damped.'
                if math.isnan(ours)
                else ''
            )
            c.append(
                Comparison(f'{label}: A_{i + 1}', 'm', 'Table 1', PAPER['A_active'][i], ours, note)
            )
            c.append(
                Comparison(
                    f'{label}: reduction of A_{i + 1} vs passive',
                    '%',
                    'Table 1',
                    PAPER['A_reduction_percent'][i],
                    reduction_percent(ours, r[base].peaks_m[i]),
                    "The seed's formula |A_p - A_a| / A_p (a magnitude: its row 2 is an increase "
                    "of the trough). " + EXPLAIN[key],
                )
            )
    plant = load_scenario(config_path(RUNS['passive'][1])).plant
    k_over_m = plant.spring_stiffness_n_per_m / plant.sprung_mass_kg
    overshoot = r['passive'].peaks_m[0] - STEP_HEIGHT_M
    paper_overshoot = PAPER['A_passive'][0] - STEP_HEIGHT_M
    accel_notes = (
        'Our step rises in 50 ms (the seed gives no crossing speed); a_1 comes from the rise and '
        'scales with '
        'its rate. ',
        'Our a_2 is about the spring force at the first overshoot, k/m_s * (A_1 - H) = '
        f'{k_over_m:.1f} 1/s^2 * '
        f"{overshoot * 1e3:.0f} mm = {k_over_m * overshoot:.2f} m/s^2. The seed's 4.01 m/s^2 with "
        "its own "
        f'{paper_overshoot * 1e3:.0f} mm overshoot would need k/m_s = '
        f'{PAPER["a_passive"][1] / paper_overshoot:.0f} 1/s^2, about twice the spring of section '
        '2; its Fig. 11 '
        'curve is not printed, so we cannot tell what else it contains. ',
    )
    for i in range(2):
        c.append(
            Comparison(
                f'passive: body acceleration peak a_{i + 1}',
                'm/s^2',
                'Table 2',
                PAPER['a_passive'][i],
                r['passive'].acceleration_peaks_m_s2[i],
                accel_notes[i] + EXPLAIN['passive_peaks'],
            )
        )
    for key in ACTIVE:
        label, _, _, base = RUNS[key]
        reductions = []
        for i in range(2):
            ours = r[key].acceleration_peaks_m_s2[i]
            red = reduction_percent(ours, r[base].acceleration_peaks_m_s2[i])
            worse = ours > r[base].acceleration_peaks_m_s2[i]
            reductions.append(red if not worse else -red)
            note = EXPLAIN[key] + (
                " Ours is LARGER than passive: the PID on z_s - z_r and the stiff oil column pass "
                "the step's "
                'road rate to the body.'
                if worse
                else ''
            )
            c.append(
                Comparison(
                    f'{label}: body acceleration peak a_{i + 1}',
                    'm/s^2',
                    'Table 2',
                    PAPER['a_active'][i],
                    ours,
                    note,
                )
            )
        c.append(
            Comparison(
                f'{label}: average reduction of a_1, a_2 vs passive (negative = increase)',
                '%',
                'Table 2',
                PAPER_SCALARS['a_average_reduction_percent'],
                float(np.mean(reductions)),
                "The seed's 61.5 % is the mean of its 45.2 and 77.8 %. " + EXPLAIN[key],
            )
        )
    c.append(
        Comparison(
            'passive: damping time',
            's',
            'section 4 (abstract: 1.61 s)',
            PAPER_SCALARS['damping_time_passive_s'],
            r['passive'].damping_time_s,
            'The seed does not define its damping time; ours is the time from the step until the '
            'body stays within '
            '5 % of the step height. The seed prints two passive values (1.61 s, 1.63 s).',
        )
    )
    for key in ACTIVE:
        label = RUNS[key][0]
        c.append(
            Comparison(
                f'{label}: damping time',
                's',
                'section 4, abstract',
                PAPER_SCALARS['damping_time_active_s'],
                r[key].damping_time_s,
                EXPLAIN[key],
            )
        )
    c.append(
        Comparison(
            'passive: damping ratio (log decrement)',
            '-',
            'section 4, abstract',
            PAPER_SCALARS['damping_ratio_passive'],
            r['passive'].damping_ratio,
            'Log decrement over the body peaks about the final value (metrics/transients.py). For '
            'comparison the '
            'body mode alone has 3500 / (2 sqrt(29000 * 1300)) = 0.285.',
        )
    )
    for key in ACTIVE:
        label = RUNS[key][0]
        c.append(
            Comparison(
                f'{label}: damping ratio (log decrement)',
                '-',
                'section 4, abstract',
                PAPER_SCALARS['damping_ratio_active'],
                r[key].damping_ratio,
                'The seed reports a LOWER ratio for the active system (0.245 < 0.260) and calls '
                'it an improvement of '
                '5.8 %, which contradicts its shorter damping time; ours rises with the shorter '
                'damping time. '
                + (
                    'NaN: fewer than two peaks above 1 % of the first, no oscillation left to '
                    'measure. '
                    if math.isnan(r[key].damping_ratio)
                    else ''
                )
                + EXPLAIN[key],
            )
        )
    rows = tuple(
        (
            RUNS[k][0],
            *(f'{p * 1e3:.1f}' if not math.isnan(p) else '-' for p in v.peaks_m),
            *(f'{a:.2f}' if not math.isnan(a) else '-' for a in v.acceleration_peaks_m_s2),
            f'{v.damping_time_s:.2f}',
            f'{v.damping_ratio:.3f}',
        )
        for k, v in r.items()
    )
    table = Table(
        'Our step responses (17.5 cm step at 0.5 s)',
        (
            'run',
            'A_1 (mm)',
            'A_2 (mm)',
            'A_3 (mm)',
            'a_1 (m/s^2)',
            'a_2 (m/s^2)',
            'damping time (s)',
            'damping ratio',
        ),
        rows,
    )
    cost_rows = tuple(
        (
            RUNS[k][0],
            f'{v["peak_body_acceleration_m_s2"]:.2f}',
            f'{v["max_suspension_travel_m"] * 1e3:.1f}',
            f'{v["rms_dynamic_tire_load_n"]:.0f}',
            f'{v["oil_consumed_m3"] * 1e3:.3f}' if not math.isnan(v['oil_consumed_m3']) else '-',
            f'{v["rms_actuator_force_n"]:.0f}',
            f'{v["peak_actuator_force_n"]:.0f}',
            f'{v["peak_actuator_power_w"] / 1e3:.2f}',
        )
        for k, v in costs.items()
    )
    cost_table = Table(
        'What each run costs (whole run)',
        (
            'run',
            'peak |a_s| (m/s^2)',
            'max travel (mm)',
            'RMS F_t - W (N)',
            'oil used (L)',
            'RMS F_a (N)',
            'peak F_a (N)',
            'peak F_a v (kW)',
        ),
        cost_rows,
    )
    notes = (
        'Parameters of section 2 with the swaps and unit readings documented in '
        'config/seed003_hydraulic_truck.yaml '
        '(C vs C_L swapped, K in N*s/m, rho 870 kg/m^3 instead of the printed 9e6, S_A = S_B, the '
        'sign of eq. 3).',
        "The seed's A_i and a_i are printed negative (its z axis points down); we compare "
        "magnitudes of the body "
        'position (A_i) and of the acceleration peaks (a_i).',
        'Passive in the seed means F_a = 0: no cylinder. The cylinder with its valve shut is not '
        'passive (it '
        'locks the oil column), so the baseline is the plant with the ideal actuator and zero '
        'demand.',
        _reachable(costs, gains),
        'Oil used is the oil taken from the supply (the integral of the flow through the valve '
        'edge open to the supply); peak F_a v is the largest mechanical power of the cylinder on '
        'the stroke; the ideal actuator of the force PID reports no flow.',
    )
    return SeedResult(
        '003',
        TITLE,
        'config/seed003_hydraulic_truck.yaml (+ config/seed003_tuned_pid.yaml), '
        'config/pid_seed003_like.yaml',
        tuple(c),
        (table, cost_table),
        notes,
    )


def _reachable(costs: dict[str, dict[str, float]], gains: dict[str, tuple[float, ...]]) -> str:
    """Whether the tuned PID reaches Table 2's reduction of the peak, why not, at what cost."""
    peak = {k: v['peak_body_acceleration_m_s2'] for k, v in costs.items()}
    change = (peak['tuned'] - peak['passive']) / peak['passive'] * 100.0
    paper = (PAPER['a_active'][0] - PAPER['a_passive'][0]) / PAPER['a_passive'][0] * 100.0
    verdict = 'reached' if change <= paper else 'not reached'

    def text(g: tuple[float, ...]) -> str:
        return ', '.join(f'{sym} {v:.3g}' for (_, sym), v in zip(PID_GAINS, g))

    scenario = load_scenario(config_path(RUNS['cylinder'][1]))
    a = scenario.actuator
    q_max = HydraulicCylinder(a).flow_gain * math.sqrt(
        a.hydraulic_supply_pressure_pa - a.hydraulic_return_pressure_pa
    )
    rise = scenario.road.step_rise_time_s
    q_step = a.hydraulic_area_b_m2 * STEP_HEIGHT_M / rise
    t, u = costs['tuned'], costs['cylinder']

    def oil(c: dict[str, float]) -> str:
        return f'{c["oil_consumed_m3"] * 1e3:.3f}'

    def kw(c: dict[str, float]) -> str:
        return f'{c["peak_actuator_power_w"] / 1e3:.1f}'

    def mm(c: dict[str, float]) -> str:
        return f'{c["max_suspension_travel_m"] * 1e3:.0f}'

    return (
        f"Tuned (suspension-tune, docs/tuning.md): {text(gains['tuned'])} (the seed's "
        f"{text(gains['cylinder'])}) give a peak body acceleration of {peak['tuned']:.2f} m/s^2, "
        f"{peak['cylinder']:.2f} with the seed's gains and {peak['passive']:.2f} passive: "
        f'{change:+.1f} % vs passive against Table 2\'s {paper:+.1f} % (a_1): {verdict}. '
        + (
            'The peak comes from the step itself, which drives the stroke faster than the valve '
            f'can follow: the step needs about S H / t_rise = {q_step * 1e3:.0f} L/s through the '
            'cylinder, the valve passes at most C_d A_max sqrt(2 (P_s - P_r) / rho) = '
            f'{q_max * 1e3:.2f} L/s at full opening, so the oil column and the piston bypass pass '
            'the step to the body whatever the spool does. '
            if q_max < q_step
            else ''
        )
        + f'Cost of the tuned run: {oil(t)} L of oil ({oil(u)} L with the seed\'s gains), peak '
        f'cylinder power {kw(t)} kW ({kw(u)} kW), max travel {mm(t)} mm (passive '
        f"{mm(costs['passive'])} mm)."
    )
