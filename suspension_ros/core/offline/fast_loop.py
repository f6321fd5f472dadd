"""The offline loop's fast path: the common configurations on plain floats, same numbers.

:func:`~suspension_ros.core.closed_loop.simulate` steps the road, controller, actuator and plant
objects of :class:`~suspension_ros.core.closed_loop.ClosedLoop` as the node graph does; per step
that builds a plant state, a controller input, an actuator output and a step result, and the
plant evaluates four derivatives. Here the same objects are called through their float-level
methods, the ones their own object-level methods (what the nodes call) are built on:

- plant: :meth:`AffineRk4Step.advance <suspension_ros.core.plant.affine_rk4.AffineRk4Step>`,
  RK4 as one affine map (the stage-by-stage RK4 on the steps where the tire may lift off), what
  :meth:`QuarterCar.step <suspension_ros.core.plant.quarter_car.QuarterCar.step>` calls;
- controller: ``state_feedback`` (:class:`~suspension_ros.core.controllers.base.StateFeedback`),
  what the law's ``command`` calls;
- actuator: :meth:`IdealActuator.advance <suspension_ros.core.actuators.ideal.IdealActuator
  .advance>`, what its ``step`` calls;
- road: ``sample_times`` (:class:`~suspension_ros.core.roads.sample.RunSampled`), the whole run
  at once where a profile gives the very floats of its per-step ``sample``; else per step.

For the laws it knows (passive, skyhook, groundhook, hybrid, clipped and on-off skyhook, LQR:
:func:`~suspension_ros.core.offline.kernel.law_family`) the regular steps, those where no value
is refused and the tire cannot lift off, are not even these calls: a kernel
(:mod:`~suspension_ros.core.offline.kernel`) writes the law, the actuator's advance and the affine
branch of the plant's step out on plain floats, the same operations in the same order, and hands
every other step back to the methods above. Where numba is installed the kernels run compiled
(:mod:`~suspension_ros.core.offline.compiled`, some 10 x faster for the whole run), else in
Python, their per-step tests done afterwards on whole chunks
(:mod:`~suspension_ros.core.offline.speculative`; some 1.5 x); the floats are the same either
way.

The plant's outputs (suspension and tire force, body acceleration) are computed once at the end,
on whole arrays, by :meth:`QuarterCar.outputs_along
<suspension_ros.core.plant.quarter_car.QuarterCar.outputs_along>` (elementwise IEEE arithmetic in
the order of the per-step :meth:`~suspension_ros.core.plant.quarter_car.QuarterCar.outputs`).
Every recorded float is the one the general path and the node graph compute.

Which configurations (:func:`general_path_reason` says why one is not): the linear plant (linear
spring and damper, no bump stops, no friction; tire damping and lift-off either way), the ideal
actuator, a controller with ``state_feedback`` (passive, skyhook, groundhook, hybrid, LQR,
clipped and on-off skyhook), any road (at constant speed, ``flat``, ``step``, ``cosine_bump``,
``speed_hump`` and ``pothole`` without noise are sampled for the whole run at once). Everything
else, nonlinear elements, the semi-active damper, pneumatic and hydraulic actuators, PID and the
pneumatic laws, takes the general path.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable
from typing import Any, NoReturn

import numpy as np

from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.controllers.passive import PassiveController
from suspension_ros.core.offline.compiled import PYTHON, kernels
from suspension_ros.core.offline.kernel import law_family
from suspension_ros.core.offline.speculative import State, run_law, run_passive
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.roads.sample import RoadProfile
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.units import NS_PER_S

#: ``on_error(k, exc)``: turn a model's error at step k into the run's error (it raises).
OnError = Callable[[int, Exception], NoReturn]


def general_path_reason(plant: QuarterCar, controller: Any, actuator: Any) -> str | None:
    """Why these models need the general path, or None when the fast path runs them."""
    if plant.affine is None:
        return 'the plant has nonlinear elements (or no loop step to prepare the affine RK4 for)'
    if type(actuator) is not IdealActuator:
        return f'the actuator is {type(actuator).__name__} (the fast path has the ideal one)'
    if getattr(controller, 'state_feedback', None) is None:
        return (
            f'the controller {type(controller).__name__} is not a state feedback (it has memory '
            'or reads the time or the body acceleration)'
        )
    return None


def run_fast(
    road: RoadProfile,
    controller: Any,
    actuator: IdealActuator,
    plant: QuarterCar,
    dt_ns: int,
    n: int,
    on_error: OnError,
) -> RunRecord:
    """Run ``n`` steps of ``dt_ns`` ns from the models' current state; the record of every step.

    The models must be ones :func:`general_path_reason` accepts. A model error at step k
    (NonFiniteInput, NonFiniteResult, an arithmetic error of the road) goes to ``on_error(k,
    exc)`` at the step the general path would meet it. The models are left as the run's models
    (the plant's held state is not updated: use the record).
    """
    affine = plant.affine
    assert affine is not None, 'run_fast: a plant without the affine step (general_path_reason)'
    times = np.arange(n, dtype=np.int64) * dt_ns / NS_PER_S
    heights, rates, failed = _road_samples(road, times)
    steps = n if failed is None else failed[0]
    family = law_family(controller)
    # The kernels' numba copies where they pay (compiled.py); the per-step loop of a law they do
    # not write out is Python either way.
    kern = kernels(steps) if family is not None else PYTHON
    if kern.compiled:
        zrl = np.ascontiguousarray(heights, dtype=float)
        vrl = np.ascontiguousarray(rates, dtype=float)
        rows: list[Any] = [np.zeros(n) for _ in range(7)]
    else:
        # Python floats are read fastest from lists; stored into array.array, they become the
        # record's arrays without a copy (np.frombuffer), where lists cost a conversion each.
        zrl, vrl = heights.tolist(), rates.tolist()
        rows = [array('d', bytes(8 * n)) for _ in range(7)]
    zs_l, vs_l, zu_l, vu_l, cmd_l, fa_l, dem_l = rows

    law = controller.state_feedback
    act = actuator.advance
    advance = affine.advance
    dt_s = affine.dt_s
    zs, vs, zu, vu = plant.state_tuple
    constants, lift_off = affine.constants, bool(affine.lift_off)
    passive = type(controller) is PassiveController
    k = 0
    try:
        if family is None:
            # A state feedback the kernels do not write out: its own method per step.
            for k in range(steps):
                zr = zrl[k]
                vr = vrl[k]
                cmd = law(zs, vs, zu, vu, zr)
                fa, target = act(dt_s, cmd)
                zs_l[k] = zs
                vs_l[k] = vs
                zu_l[k] = zu
                vu_l[k] = vu
                cmd_l[k] = cmd
                fa_l[k] = fa
                dem_l[k] = target
                zs, vs, zu, vu = advance(zs, vs, zu, vu, fa, zr, vr)
        elif passive and actuator.idle:
            # Passive from rest: the actuator's advance(dt, 0.0) returns (0.0, 0.0) at every step
            # (IdealActuator.idle), so the force and demand rows stay the zeros they are. The
            # kernel takes the regular steps, the plant's step the others (kernel.py); in Python
            # with its tests on whole chunks (speculative.py).

            def plant_step(j: int, state: State) -> State:
                nonlocal k
                k = j
                zs_l[j], vs_l[j], zu_l[j], vu_l[j] = state
                return advance(*state, 0.0, float(zrl[j]), float(vrl[j]))

            if not kern.compiled:
                views = tuple(np.frombuffer(row, dtype=float) for row in rows[:4])
                zs, vs, zu, vu = run_passive(
                    steps, (zs, vs, zu, vu), zrl, vrl, tuple(rows[:4]), views,  # type: ignore[arg-type]
                    (heights, rates), constants, lift_off, plant_step,
                )  # fmt: skip
                k = steps
            while k < steps:
                k, zs, vs, zu, vu, _ = kern.run_passive_steps(
                    k, steps, zs, vs, zu, vu, zrl, vrl, zs_l, vs_l, zu_l, vu_l, constants, lift_off
                )
                if k < steps:
                    zs, vs, zu, vu = plant_step(k, (zs, vs, zu, vu))
                    k += 1
        else:
            code, gains = family
            limits = actuator.step_constants(dt_s)
            f = actuator.force_n

            def models_step(j: int, state: State, f: float) -> tuple[State, float]:
                """Step j through the models' methods, as above; (new state, force)."""
                nonlocal k
                k = j
                actuator.set_force(f)
                zr = float(zrl[j])
                vr = float(vrl[j])
                cmd = 0.0 if passive else law(*state, zr)
                fa, target = act(dt_s, cmd)
                zs_l[j], vs_l[j], zu_l[j], vu_l[j] = state
                cmd_l[j] = cmd
                fa_l[j] = fa
                dem_l[j] = target
                return advance(*state, fa, zr, vr), fa

            if not kern.compiled:
                views = [np.frombuffer(row, dtype=float) for row in rows]
                (zs, vs, zu, vu), f = run_law(
                    steps, (zs, vs, zu, vu), f, zrl, vrl, rows, views, (heights, rates),  # type: ignore[arg-type]
                    code, gains, limits, constants, lift_off, models_step,
                )  # fmt: skip
                k = steps
            while k < steps:
                k, zs, vs, zu, vu, f = kern.run_steps(
                    k, steps, zs, vs, zu, vu, f, zrl, vrl, zs_l, vs_l, zu_l, vu_l,
                    cmd_l, fa_l, dem_l, code, gains, limits, constants, lift_off,
                )  # fmt: skip
                if k < steps:
                    (zs, vs, zu, vu), f = models_step(k, (zs, vs, zu, vu), f)
                    k += 1
            actuator.set_force(f)
    except (ArithmeticError, ValueError) as exc:
        on_error(k, exc)
    if failed is not None:
        on_error(*failed)

    rec = RunRecord.empty(0)
    rec.time_s = times
    rec.road_height_m = heights
    rec.road_rate_m_s = rates
    (
        rec.sprung_position_m,
        rec.sprung_velocity_m_s,
        rec.unsprung_position_m,
        rec.unsprung_velocity_m_s,
        rec.command_n,
        rec.actuator_force_n,
        rec.actuator_demand_n,
    ) = (row if kern.compiled else np.frombuffer(row, dtype=float) for row in rows)
    # The outputs at t_k, with the inputs the plant held over step k-1 (its state before step 0).
    held_zr, held_vr, held_fa, held_h = plant.held_inputs
    h = np.full(n, dt_s)
    h[:1] = held_h
    rec.suspension_force_n, rec.tire_force_n, rec.body_acceleration_m_s2 = plant.outputs_along(
        rec.sprung_position_m,
        rec.sprung_velocity_m_s,
        rec.unsprung_position_m,
        rec.unsprung_velocity_m_s,
        _previous(heights, held_zr),
        _previous(rates, held_vr),
        _previous(rec.actuator_force_n, held_fa),
        h,
    )
    return rec


def _previous(values: np.ndarray, first: float) -> np.ndarray:
    """``[first, values[0], ..., values[-2]]``: what was held over the step before each row."""
    out = np.empty_like(values)
    if out.size:
        out[0] = first
        out[1:] = values[:-1]
    return out


def _road_samples(
    road: RoadProfile, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray, tuple[int, Exception] | None]:
    """(heights m, rates m/s, None or (k, error) of the first step whose sample raised).

    The whole run at once where the road can (``sample_times``), else per step; samples after a
    failed one are 0 and never used. A whole-run sampling that raises is done again per step, to
    find the step.
    """
    sample_times = getattr(road, 'sample_times', None)
    try:
        whole = sample_times(times) if sample_times is not None else None
    except (ArithmeticError, ValueError):
        whole = None
    if whole is not None:
        return whole[0], whole[1], None
    heights = np.zeros(times.shape)
    rates = np.zeros(times.shape)
    sample = road.sample
    for k, t in enumerate(times.tolist()):
        try:
            s = sample(t)
        except (ArithmeticError, ValueError) as exc:
            return heights, rates, (k, exc)
        heights[k] = s.height_m
        rates[k] = s.rate_m_s
    return heights, rates, None
