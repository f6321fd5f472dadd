"""``suspension-benchmark --offline``: the offline loop beside solve_ivp and a bare RK4, one run.

The problem is the one :func:`~suspension_ros.core.closed_loop.simulate` solves, the loop as the
node graph runs it: per step k of ``dt`` the road sampled at t_k and held as a first-order hold,
the controller's law evaluated on the state at t_k, the ideal actuator advanced over the step on
that demand and its force held. A scenario of the fast path is required (the linear plant, the
ideal actuator, a state-feedback law; :mod:`suspension_ros.core.offline.fast_loop`).

Measured in one invocation, interleaved repeat by repeat (best of each):

- ``simulate``: the offline loop, fast path (what ``suspension-sim`` runs), and the general path
  (``fast=False``, :class:`~suspension_ros.core.closed_loop.ClosedLoop` step by step);
- the floor: a bare stage-by-stage RK4 loop on plain floats, the plant alone (no controller, no
  actuator: their forces from the run fed in), the state into lists;
- ``solve_ivp`` on the same sampled loop, restarted at every step: what any law that reads the
  state needs (it acts at the samples). Its tolerance hardly matters here (one RK45 step per
  1 ms step is more accurate than ours at any rtol), so the loosest of the grid is taken;
- ``solve_ivp`` restarted only where the held inputs change: possible when they do not depend on
  the state (the passive law; the road is known in advance), here on the flat road before and
  after the bump. Of RK45, DOP853 and LSODA over rtol 1e-3 ... 1e-10 (half decades, atol rtol
  times each state's peak), the fastest whose error is no smaller than ours.

Errors are against a fine reference of the same problem: RK4 at ``dt / 16`` with the same held
inputs (the law and the actuator at the 1 ms samples of its own state), written here from the
equations of motion; the error of a run is the largest ``|x - x_ref|`` over the run relative to
the peak ``|x_ref|``, the worst of the four state variables. Ratios are the other time over ours:
how many times faster the offline loop is.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from suspension_ros.benchmarking.tables import format_table
from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.closed_loop import ClosedLoop, simulate
from suspension_ros.core.controllers.factory import make_controller
from suspension_ros.core.offline.compiled import compiled_kernels, kernel_choice
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.scenario import Scenario, load_scenario

#: Repeats of each timed configuration (best taken); the slow per-step solve_ivp gets fewer.
REPEATS = 7
SLOW_REPEATS = 2
#: The reference's substeps per loop step.
REFERENCE_SUBSTEPS = 16
#: solve_ivp's relative tolerances tried, loosest first; its methods tried where it can merge.
RTOLS = tuple(10.0 ** (-3.0 - 0.5 * i) for i in range(15))
METHODS = ('RK45', 'DOP853', 'LSODA')
#: The targets of the offline loop (x real time; times faster than solve_ivp at equal accuracy).
TARGET_REAL_TIME = 300.0
TARGET_SOLVE_IVP = 20.0

#: The fast path's two rows: its kernels in Python, and compiled by numba where numba is.
PYTHON_ROW = 'simulate, fast path, Python kernels'
COMPILED_ROW = 'simulate, fast path, compiled kernels'

Held = tuple[list[float], list[float], list[float]]


@dataclass(frozen=True)
class LoopProblem:
    """The sampled loop of a scenario: plant parameters, road samples, law and actuator.

    ``heights`` (m) and ``rates`` (m/s) are the road samples at t_k = k dt, as the run's record
    holds them (the road is independent of the state).
    """

    scenario: Scenario
    dt_s: float
    n: int
    heights: list[float]
    rates: list[float]

    @property
    def plant(self) -> QuarterCarParams:
        return self.scenario.plant

    @property
    def passive(self) -> bool:
        return self.scenario.controller.type == 'passive'

    def models(self) -> tuple[Callable[..., float], IdealActuator]:
        """A fresh law (``state_feedback``) and actuator, as the loop starts them."""
        law = make_controller(self.scenario.controller)
        return law.state_feedback, IdealActuator(self.scenario.actuator)  # type: ignore[attr-defined]

    def open_loop_inputs(self) -> Held:
        """(heights, rates, forces) per step, where they do not depend on the state (passive)."""
        assert self.passive, 'open_loop_inputs: the inputs of a feedback law depend on the state'
        actuator = IdealActuator(self.scenario.actuator)
        forces = [actuator.advance(self.dt_s, 0.0)[0] for _ in range(self.n)]
        return self.heights, self.rates, forces


def load_problem(
    path: Path, duration_s: float, overrides: Sequence[str] = ()
) -> tuple[LoopProblem, Any]:
    """(the problem, the fast path's record of it) for the scenario file ``path``.

    ``overrides``: ``[node:]name:=value`` as suspension-sim's ``-p``. Raises ValueError when the
    scenario is not one of the fast path's (the benchmark is of it).
    """
    scenario = load_scenario(path, list(overrides))
    reason = ClosedLoop(scenario).general_path_reason
    if reason is not None:
        raise ValueError(f'{path}: not a scenario of the fast path ({reason})')
    record = simulate(scenario, duration_s)
    problem = LoopProblem(
        scenario,
        ClosedLoop(scenario).dt_s,
        len(record),
        record.road_height_m.tolist(),
        record.road_rate_m_s.tolist(),
    )
    return problem, record


def plant_rhs(p: QuarterCarParams) -> Callable[..., list[float]]:
    """``f(t, y, zr, vr, fa, t_k)``: the plant's derivative with the inputs held from t_k.

    Written from the equations of motion (core/plant/quarter_car.py module docstring), tire
    lift-off included; independent of the plant's code.
    """
    ms, mu = p.sprung_mass_kg, p.unsprung_mass_kg
    ks, cs = p.spring_stiffness_n_per_m, p.damping_n_s_per_m
    kt, ct = p.tire_stiffness_n_per_m, p.tire_damping_n_s_per_m
    w = (ms + mu) * p.gravity_m_s2
    lift_off = p.tire_lift_off

    def rhs(t: float, y: Any, zr: float, vr: float, fa: float, tk: float) -> list[float]:
        zs, vs, zu, vu = y
        f_susp = -ks * (zs - zu) - cs * (vs - vu) + fa
        f_tire = w + kt * (zr + vr * (t - tk) - zu) + ct * (vr - vu)
        if lift_off and f_tire < 0.0:
            f_tire = 0.0
        return [vs, f_susp / ms, vu, (f_tire - f_susp - w) / mu]

    return rhs


def rk4_loop(problem: LoopProblem, substeps: int, forces: list[float] | None = None) -> np.ndarray:
    """RK4 at ``dt / substeps`` on the sampled loop; the state at every t_k, shape (n, 4).

    The law and the actuator act at the samples on this integration's own state, unless
    ``forces`` (N per step) are given (the floor's open loop).
    """
    rhs = plant_rhs(problem.plant)
    law, actuator = problem.models()
    dt, h = problem.dt_s, problem.dt_s / substeps
    y = [
        problem.plant.initial_sprung_displacement_m,
        0.0,
        problem.plant.initial_unsprung_displacement_m,
        0.0,
    ]
    out = np.empty((problem.n, 4))
    for k in range(problem.n):
        out[k] = y
        zr, vr, tk = problem.heights[k], problem.rates[k], k * dt
        if forces is None:
            fa = actuator.advance(dt, law(y[0], y[1], y[2], y[3], zr))[0]
        else:
            fa = forces[k]
        for j in range(substeps):
            t = tk + j * h
            k1 = rhs(t, y, zr, vr, fa, tk)
            k2 = rhs(t + 0.5 * h, [a + 0.5 * h * b for a, b in zip(y, k1)], zr, vr, fa, tk)
            k3 = rhs(t + 0.5 * h, [a + 0.5 * h * b for a, b in zip(y, k2)], zr, vr, fa, tk)
            k4 = rhs(t + h, [a + h * b for a, b in zip(y, k3)], zr, vr, fa, tk)
            y = [
                a + (h / 6.0) * (b + 2.0 * c + 2.0 * d + e)
                for a, b, c, d, e in zip(y, k1, k2, k3, k4)
            ]
    return out


def bare_rk4(p: QuarterCarParams, dt: float, held: Held) -> list[list[float]]:
    """The floor: stage-by-stage RK4 of the plant on plain floats, inputs held per step.

    ``held``: road heights (m), rates (m/s) and actuator forces (N) per step. No controller, no
    actuator, no object per step: the state into four lists. The cheapest stage-by-stage loop in
    Python we could write.
    """
    ms, mu = p.sprung_mass_kg, p.unsprung_mass_kg
    ks, cs = p.spring_stiffness_n_per_m, p.damping_n_s_per_m
    kt, ct = p.tire_stiffness_n_per_m, p.tire_damping_n_s_per_m
    w = (ms + mu) * p.gravity_m_s2
    lift_off = p.tire_lift_off
    half, sixth = 0.5 * dt, dt / 6.0
    heights, rates, forces = held
    n = len(heights)
    zs_l, vs_l, zu_l, vu_l = [0.0] * n, [0.0] * n, [0.0] * n, [0.0] * n
    zs, vs = p.initial_sprung_displacement_m, 0.0
    zu, vu = p.initial_unsprung_displacement_m, 0.0
    for k in range(n):
        zs_l[k], vs_l[k], zu_l[k], vu_l[k] = zs, vs, zu, vu
        zr, vr, fa = heights[k], rates[k], forces[k]
        # Stage 1 .. 4, each: suspension force, clamped tire force, accelerations.
        fs = -ks * (zs - zu) - cs * (vs - vu) + fa
        ft = w + kt * (zr - zu) + ct * (vr - vu)
        ft = 0.0 if lift_off and ft < 0.0 else ft
        a1s, a1u = fs / ms, (ft - fs - w) / mu
        zs2, vs2, zu2, vu2 = zs + half * vs, vs + half * a1s, zu + half * vu, vu + half * a1u
        zr2 = zr + half * vr
        fs = -ks * (zs2 - zu2) - cs * (vs2 - vu2) + fa
        ft = w + kt * (zr2 - zu2) + ct * (vr - vu2)
        ft = 0.0 if lift_off and ft < 0.0 else ft
        a2s, a2u = fs / ms, (ft - fs - w) / mu
        zs3, vs3, zu3, vu3 = zs + half * vs2, vs + half * a2s, zu + half * vu2, vu + half * a2u
        fs = -ks * (zs3 - zu3) - cs * (vs3 - vu3) + fa
        ft = w + kt * (zr2 - zu3) + ct * (vr - vu3)
        ft = 0.0 if lift_off and ft < 0.0 else ft
        a3s, a3u = fs / ms, (ft - fs - w) / mu
        zs4, vs4, zu4, vu4 = zs + dt * vs3, vs + dt * a3s, zu + dt * vu3, vu + dt * a3u
        fs = -ks * (zs4 - zu4) - cs * (vs4 - vu4) + fa
        ft = w + kt * (zr + dt * vr - zu4) + ct * (vr - vu4)
        ft = 0.0 if lift_off and ft < 0.0 else ft
        a4s, a4u = fs / ms, (ft - fs - w) / mu
        zs = zs + sixth * (vs + 2.0 * vs2 + 2.0 * vs3 + vs4)
        vs = vs + sixth * (a1s + 2.0 * a2s + 2.0 * a3s + a4s)
        zu = zu + sixth * (vu + 2.0 * vu2 + 2.0 * vu3 + vu4)
        vu = vu + sixth * (a1u + 2.0 * a2u + 2.0 * a3u + a4u)
    return [zs_l, vs_l, zu_l, vu_l]


def textbook_rk4(p: QuarterCarParams, dt: float, held: Held) -> list[list[float]]:
    """:func:`bare_rk4` as RK4 is usually written: a derivative function, tuples for the stages.

    The same floats' worth of work with a Python call per stage evaluation; the stage-by-stage
    loop as the plant wrote it before the affine map, minus its objects and checks.
    """
    ms, mu = p.sprung_mass_kg, p.unsprung_mass_kg
    ks, cs = p.spring_stiffness_n_per_m, p.damping_n_s_per_m
    kt, ct = p.tire_stiffness_n_per_m, p.tire_damping_n_s_per_m
    w = (ms + mu) * p.gravity_m_s2
    lift_off = p.tire_lift_off

    def deriv(
        x: tuple[float, ...], zr: float, vr: float, fa: float
    ) -> tuple[float, float, float, float]:
        zs, vs, zu, vu = x
        fs = -ks * (zs - zu) - cs * (vs - vu) + fa
        ft = w + kt * (zr - zu) + ct * (vr - vu)
        if lift_off and ft < 0.0:
            ft = 0.0
        return vs, fs / ms, vu, (ft - fs - w) / mu

    heights, rates, forces = held
    n = len(heights)
    out: list[list[float]] = [[0.0] * n for _ in range(4)]
    x: tuple[float, ...] = (
        p.initial_sprung_displacement_m,
        0.0,
        p.initial_unsprung_displacement_m,
        0.0,
    )
    for k in range(n):
        for i in range(4):
            out[i][k] = x[i]
        zr, vr, fa = heights[k], rates[k], forces[k]
        k1 = deriv(x, zr, vr, fa)
        k2 = deriv(tuple(a + 0.5 * dt * b for a, b in zip(x, k1)), zr + 0.5 * dt * vr, vr, fa)
        k3 = deriv(tuple(a + 0.5 * dt * b for a, b in zip(x, k2)), zr + 0.5 * dt * vr, vr, fa)
        k4 = deriv(tuple(a + dt * b for a, b in zip(x, k3)), zr + dt * vr, vr, fa)
        x = tuple(
            a + (dt / 6.0) * (b + 2.0 * c + 2.0 * d + e)
            for a, b, c, d, e in zip(x, k1, k2, k3, k4)
        )
    return out


def solve_ivp_loop(
    problem: LoopProblem, method: str, rtol: float, atol: np.ndarray, merge: bool
) -> np.ndarray:
    """``scipy.integrate.solve_ivp`` on the sampled loop; the state at every t_k, shape (n, 4).

    Restarted at every step (the law acts on the state at each sample), or with ``merge`` (a
    passive run) only where the held inputs change: runs of steps with a zero road rate and the
    same road height and force are one call.
    """
    from scipy.integrate import solve_ivp  # scipy.integrate costs ~0.2 s at import

    rhs = plant_rhs(problem.plant)
    dt, n = problem.dt_s, problem.n
    law, actuator = problem.models()
    held = problem.open_loop_inputs() if merge else None
    heights, rates = problem.heights, problem.rates
    y = np.array(
        [
            problem.plant.initial_sprung_displacement_m,
            0.0,
            problem.plant.initial_unsprung_displacement_m,
            0.0,
        ]
    )
    out = np.empty((n, 4))
    k = 0
    while k < n:
        zr, vr = heights[k], rates[k]
        j = k + 1
        if held is not None:
            fa = held[2][k]
            while j < n and vr == 0.0 and rates[j] == 0.0 and (heights[j], held[2][j]) == (zr, fa):
                j += 1
        else:
            fa = actuator.advance(dt, law(y[0], y[1], y[2], y[3], zr))[0]
        out[k] = y
        sol = solve_ivp(
            rhs,
            (k * dt, j * dt),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            t_eval=np.arange(k + 1, j + 1) * dt,
            args=(zr, vr, fa, k * dt),
        )
        if not sol.success:
            raise RuntimeError(f'solve_ivp {method} rtol {rtol:g}: {sol.message}')
        states = sol.y.T
        out[k + 1 : j] = states[:-1]
        y = states[-1]
        k = j
    return out


def relative_error(x: np.ndarray, reference: np.ndarray) -> float:
    """Largest ``|x - ref|`` over the run relative to the peak ``|ref|``, worst state variable."""
    peak = np.abs(reference).max(axis=0)
    peak[peak == 0.0] = 1.0
    return float(np.max(np.abs(x - reference).max(axis=0) / peak))


def _timed(fn: Callable[[], Any], times: list[float]) -> Any:
    """Call ``fn``, append its wall time (s) to ``times``; its result."""
    t0 = time.perf_counter()
    result = fn()
    times.append(time.perf_counter() - t0)
    return result


def _states(record: Any) -> np.ndarray:
    return np.column_stack(
        [
            record.sprung_position_m,
            record.sprung_velocity_m_s,
            record.unsprung_position_m,
            record.unsprung_velocity_m_s,
        ]
    )


def _matched_tolerances(
    problem: LoopProblem, reference: np.ndarray, ours: float, methods: Sequence[str]
) -> list[tuple[str, float, float]]:
    """Per method, (method, rtol, error) of the tightest merged solve_ivp no more accurate than us.

    From the loosest rtol of :data:`RTOLS` on, the last one whose error is not below ours (the
    loosest if even that one is more accurate, the tightest if none is).
    """
    peak = np.abs(reference).max(axis=0)
    peak[peak == 0.0] = 1.0
    found = []
    for method in methods:
        chosen: tuple[str, float, float] | None = None
        for rtol in RTOLS:
            error = relative_error(
                solve_ivp_loop(problem, method, rtol, rtol * peak, merge=True), reference
            )
            if error < ours and chosen is not None:
                break
            chosen = (method, rtol, error)
        assert chosen is not None
        found.append(chosen)
    return found


def run_offline(
    path: Path,
    duration_s: float,
    repeats: int | None = None,
    slow_repeats: int | None = None,
    overrides: Sequence[str] = (),
    methods: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Every measurement of the module docstring for the scenario ``path``; a results dict.

    ``duration_s`` (s) of the scenario, ``repeats`` of each fast configuration and
    ``slow_repeats`` of the per-step solve_ivp (best taken; default :data:`REPEATS`,
    :data:`SLOW_REPEATS`), ``overrides`` as for :func:`load_problem`, ``methods`` of solve_ivp
    tried where it can merge (default :data:`METHODS`).
    """
    repeats = REPEATS if repeats is None else repeats
    slow_repeats = SLOW_REPEATS if slow_repeats is None else slow_repeats
    problem, record = load_problem(path, duration_s, overrides)
    reference = rk4_loop(problem, REFERENCE_SUBSTEPS)
    ours_error = relative_error(_states(record), reference)
    held: Held = (problem.heights, problem.rates, record.actuator_force_n.tolist())
    floor_states = np.array(bare_rk4(problem.plant, problem.dt_s, held)).T
    peak = np.abs(reference).max(axis=0)
    peak[peak == 0.0] = 1.0
    methods = METHODS if methods is None else methods
    matched = (
        _matched_tolerances(problem, reference, ours_error, methods) if problem.passive else []
    )

    textbook_states = np.array(textbook_rk4(problem.plant, problem.dt_s, held)).T
    timings: dict[str, list[float]] = {
        k: [] for k in ('fast', 'compiled', 'general', 'floor', 'textbook')
    }
    merged_times: list[list[float]] = [[] for _ in matched]
    scenario = problem.scenario
    # The compiled kernels' one-off cost in this process (numba's import, then a compilation or
    # a load from its cache), before any timed run.
    start = time.perf_counter()
    with kernel_choice('1'):
        compiled = compiled_kernels()
    first_use_s = time.perf_counter() - start
    for _ in range(repeats):
        with kernel_choice('0'):
            _timed(lambda: simulate(scenario, duration_s), timings['fast'])
        if compiled is not None:
            with kernel_choice('1'):
                _timed(lambda: simulate(scenario, duration_s), timings['compiled'])
        _timed(lambda: simulate(scenario, duration_s, fast=False), timings['general'])
        _timed(lambda: bare_rk4(problem.plant, problem.dt_s, held), timings['floor'])
        _timed(lambda: textbook_rk4(problem.plant, problem.dt_s, held), timings['textbook'])
        for (method, rtol, _), times in zip(matched, merged_times):
            _timed(
                lambda: solve_ivp_loop(problem, method, rtol, rtol * peak, merge=True),
                times,
            )
    per_step: list[float] = []
    per_step_states = np.empty(0)
    for _ in range(slow_repeats):
        per_step_states = _timed(
            lambda: solve_ivp_loop(problem, 'RK45', RTOLS[0], RTOLS[0] * peak, merge=False),
            per_step,
        )
    general_error = relative_error(_states(simulate(scenario, duration_s, fast=False)), reference)
    simulated = problem.n * problem.dt_s
    with kernel_choice('0'):
        python_error = relative_error(_states(simulate(scenario, duration_s)), reference)
    rows = [(PYTHON_ROW, timings['fast'], python_error, 'the kernels in Python')]
    if compiled is not None:
        with kernel_choice('1'):
            compiled_error = relative_error(_states(simulate(scenario, duration_s)), reference)
        rows.append(
            (
                COMPILED_ROW,
                timings['compiled'],
                compiled_error,
                f'numba {_numba_version()}; first use in this process {first_use_s:.2f} s',
            )
        )
    rows += [
        ('simulate, general path (ClosedLoop.step)', timings['general'], general_error, ''),
        (
            'bare float RK4 loop, plant only (floor)',
            timings['floor'],
            relative_error(floor_states, reference),
            'stage by stage written out, inputs fed in',
        ),
        (
            'textbook float RK4 loop, plant only',
            timings['textbook'],
            relative_error(textbook_states, reference),
            'a derivative function, tuples per stage',
        ),
        (
            'solve_ivp, restarted at every step',
            per_step,
            relative_error(per_step_states, reference),
            f'RK45, rtol {RTOLS[0]:.0e} (the loosest tried)',
        ),
    ]
    if matched:
        # The fastest of the methods at its matched tolerance; the others in the note.
        fastest = min(range(len(matched)), key=lambda i: min(merged_times[i]))
        method, rtol, error = matched[fastest]
        others = ', '.join(
            f'{m} {min(t):.3f} s at rtol {r:.1e}'
            for (m, r, _), t in zip(matched, merged_times)
            if m != method
        )
        rows.append(
            (
                'solve_ivp, restarted where the inputs change',
                merged_times[fastest],
                error,
                f'{method}, rtol {rtol:.1e}, the fastest matched (passive: inputs known in '
                f'advance){"; " + others if others else ""}',
            )
        )
    python_s = min(timings['fast'])
    compiled_s = min(timings['compiled']) if compiled is not None else None
    results = []
    for label, seconds, error, note in rows:
        best = min(seconds)
        results.append(
            {
                'label': label,
                'seconds': best,
                'runs': len(seconds),
                'x_real_time': simulated / best,
                'ours_faster': best / python_s,
                'compiled_faster': None if compiled_s is None else best / compiled_s,
                'error': error,
                'note': note,
            }
        )
    return {
        'scenario': str(path),
        'controller': scenario.controller.type,
        'duration_s': simulated,
        'steps': problem.n,
        'time_step_s': problem.dt_s,
        'reference': f'RK4 at dt / {REFERENCE_SUBSTEPS}, the same held inputs',
        'compiled_first_use_s': first_use_s if compiled is not None else None,
        'rows': results,
    }


def format_offline(results: dict[str, Any], markdown: bool) -> str:
    """The table (ratios first) and the targets, met or missed, for each of the fast rows."""
    by_label = {r['label']: r for r in results['rows']}
    fast_rows = [by_label[k] for k in (PYTHON_ROW, COMPILED_ROW) if k in by_label]
    with_compiled = COMPILED_ROW in by_label
    header = ['configuration', 'x slower than Python kernels']
    header += ['x slower than compiled'] if with_compiled else []
    header += ['x real time', 'time s', 'error', 'note']
    rows = []
    for r in results['rows']:
        ratios = [f"{r['ours_faster']:.3g}"]
        ratios += [f"{r['compiled_faster']:.3g}"] if with_compiled else []
        rows.append(
            [r['label'], *ratios, f"{r['x_real_time']:.3g}", f"{r['seconds']:.4f}"]
            + [f"{r['error']:.2e}", r['note']]
        )
    lines = [
        f"offline loop: {results['scenario']}, controller {results['controller']}, "
        f"{results['duration_s']:g} s at dt = {results['time_step_s']:g} s "
        f"({results['steps']} steps); errors against {results['reference']}"
        + ('' if with_compiled else '; numba not installed: no compiled row'),
        '',
        format_table(header, rows, markdown),
        '',
    ]
    for fast in fast_rows:
        key = 'ours_faster' if fast['label'] == PYTHON_ROW else 'compiled_faster'
        lines.append(
            _target(
                f'{fast["label"]}: >= {TARGET_REAL_TIME:g} x real time',
                fast['x_real_time'],
                TARGET_REAL_TIME,
                'x real time',
            )
        )
        for r in results['rows']:
            if r['label'].startswith('solve_ivp'):
                lines.append(
                    _target(
                        f'{fast["label"]}: >= {TARGET_SOLVE_IVP:g} x {r["label"]} (its error '
                        f'{r["error"]:.1e}, ours {fast["error"]:.1e})',
                        r[key],
                        TARGET_SOLVE_IVP,
                        'x',
                    )
                )
    return '\n'.join(lines)


def _numba_version() -> str:
    import numba  # noqa: PLC0415 - only where the compiled kernels ran, which imported it

    return str(numba.__version__)


def _target(what: str, value: float, target: float, unit: str) -> str:
    state = 'met' if value >= target else 'MISSED'
    return f'target {what}: {state} ({value:.3g} {unit})'


def main_offline(
    path: Path, duration_s: float, header: str, json_out: bool = False, markdown: bool = False
) -> int:
    """``suspension-benchmark --offline``: measure, print (text, Markdown or JSON); exit code.

    0, or 2 when the scenario is not one of the fast path's. ``header``: the command and the
    machine, printed first.
    """
    try:
        results = run_offline(path, duration_s)
    except (ValueError, OSError) as exc:
        print(f'suspension-benchmark --offline: {exc}', file=sys.stderr)
        return 2
    if json_out:
        print(json.dumps({'header': header, **results}, indent=2))
    else:
        print(header + '\n')
        print(format_offline(results, markdown))
    return 0
