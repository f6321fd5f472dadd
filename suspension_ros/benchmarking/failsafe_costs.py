"""Microbenchmark (not a test): per-step cost of the input checks and the fail-safe objects, in us.

Run: ``.venv/bin/python -m suspension_ros.benchmarking.failsafe_costs``. Each figure is the
best of 7 repeats of 200 000 calls (the minimum is the one least disturbed by other load). The
model rows give the whole step including its checks; the checks' own share is the ``isfinite``
rows (the expressions the models evaluate per step).
"""

from __future__ import annotations

import timeit
from math import isfinite

from suspension_ros.core.actuators.factory import make_actuator
from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.failsafe import FailSafeParams, InputCheck, PassiveRamp, Watchdog
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.plant.state import PlantState

N = 200_000


def per_call_us(stmt: str, env: dict, number: int = N) -> float:
    """The best of 7 repeats of ``number`` calls of ``stmt`` in ``env``, per call, in us."""
    return min(timeit.repeat(stmt, globals=env, number=number, repeat=7)) / number * 1e6


def main(number: int = N) -> None:
    """Print each row's cost per call in us, each the best of 7 repeats of ``number`` calls."""
    fs, ap = FailSafeParams(), ActuatorParams()
    check = InputCheck.for_actuator(fs, ap)
    ramp = PassiveRamp.for_actuator(fs, ap)
    dog = Watchdog(fs.input_deadline_s)
    dog.feed(0)
    state = PlantState(0.01, 0.2, -0.005, -0.1)
    env = {
        'check': check,
        'ramp': ramp,
        'dog': dog,
        'state': state,
        'isfinite': isfinite,
        'ideal': make_actuator(ap),
        'semi': make_actuator(ActuatorParams(type='semi_active')),
        'plant': QuarterCar(QuarterCarParams()),
        'a': 812.5,
        'b': 0.02,
        'c': 0.4,
        'd': 0.001,
    }
    rows = [
        ('empty statement (timeit overhead)', 'pass'),
        ('model check: 2 isfinite (ideal)', 'isfinite(a) and isfinite(d)'),
        (
            'model check: 4 isfinite (plant inputs / plant result)',
            'isfinite(a) and isfinite(b) and isfinite(c) and isfinite(d)',
        ),
        ('InputCheck.ok(command)', "check.ok('command', a)"),
        ('InputCheck.state_ok(state)', 'check.state_ok(state)'),
        ('Watchdog.fresh(now)', 'dog.fresh(3_000_000)'),
        ('Watchdog.feed(arrival, latency)', 'dog.feed(3_000_000, 1_000_000)'),
        ('PassiveRamp.step, OK', 'ramp.step(0.001, a)'),
        (
            'actuator node per step: ok+state_ok+fresh+ramp',
            "check.ok('command', a) and check.state_ok(state) and dog.fresh(3_000_000); "
            "ramp.step(0.001, a)",
        ),
        ('IdealActuator.step (with its check)', 'ideal.step(0.001, a, state)'),
        ('SemiActiveDamper.step (with its check)', 'semi.step(0.001, -a, state)'),
        ('QuarterCar.step (with its checks)', 'plant.step(0.001, b, c, a)'),
    ]
    base = per_call_us('pass', env, number)
    for label, stmt in rows:
        t = per_call_us(stmt, env, number)
        print(f'{label:55s} {t:7.3f} us   ({t - base:6.3f} us above the empty statement)')
    fault = PassiveRamp.for_actuator(fs, ap)
    fault.step(0.001, 4000.0)
    env['fault'] = fault
    t = per_call_us("fault.step(0.001, 4000.0, 'stale', False)", env, max(1, number // 4))
    print(f"{'PassiveRamp.step, fault (ramping, then passive)':55s} {t:7.3f} us")


if __name__ == '__main__':
    main()
