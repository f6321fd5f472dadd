"""The laws that are a function of the state and road height: ``state_feedback`` is ``command``.

The offline loop's fast path calls ``state_feedback`` on floats, the controller node ``command``
on its messages; both must give the same float. Each law's value is also checked against its
formula (from its module's docstring), written out here.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from suspension_ros.core.controllers.base import ControllerInput
from suspension_ros.core.controllers.factory import make_controller
from suspension_ros.core.controllers.params import CONTROLLER_TYPES, ControllerParams
from suspension_ros.core.plant.state import PlantState
from suspension_ros.core.roads.sample import RoadSample

C_SKY, C_GND, C_HYB, ALPHA, C_ON, C_OFF = 2500.0, 1800.0, 3000.0, 0.3, 4000.0, 300.0
PARAMS = {
    'skyhook_gain_n_s_per_m': C_SKY,
    'groundhook_gain_n_s_per_m': C_GND,
    'hybrid_gain_n_s_per_m': C_HYB,
    'hybrid_alpha': ALPHA,
    'on_off_high_damping_n_s_per_m': C_ON,
    'on_off_low_damping_n_s_per_m': C_OFF,
}
Formula = Callable[[float, float, float, float, float], float]
FORMULAS: dict[str, Formula | None] = {
    'passive': lambda zs, vs, zu, vu, zr: 0.0,
    'skyhook': lambda zs, vs, zu, vu, zr: -C_SKY * vs,
    'groundhook': lambda zs, vs, zu, vu, zr: C_GND * vu,
    'hybrid': lambda zs, vs, zu, vu, zr: C_HYB * (ALPHA * -vs + (1.0 - ALPHA) * vu),
    'skyhook_clipped': lambda zs, vs, zu, vu, zr: -C_SKY * vs if vs * (vs - vu) > 0.0 else 0.0,
    'skyhook_on_off': lambda zs, vs, zu, vu, zr: (
        -(C_ON if vs * (vs - vu) > 0.0 else C_OFF) * (vs - vu)
    ),
    'lqr': None,  # -K x with the design's gain: checked against the gain below
}


def lqr_formula(law: object) -> Formula:
    """-K x, x = [z_s - z_u, v_s, z_u - z_r, v_u], with the design's gain."""
    k1, k2, k3, k4 = law.gain  # type: ignore[attr-defined]

    def formula(zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        return -(k1 * (zs - zu) + k2 * vs + k3 * (zu - zr) + k4 * vu)

    return formula


@pytest.mark.parametrize('law_type', sorted(FORMULAS))
def test_state_feedback_is_command_and_its_formula(law_type: str) -> None:
    law = make_controller(ControllerParams(type=law_type, **PARAMS))
    formula = FORMULAS[law_type] or lqr_formula(law)
    rng = np.random.default_rng(5)
    for _ in range(500):
        zs, zu, zr = (float(v) for v in rng.normal(0.0, 0.02, 3))
        vs, vu, vr = (float(v) for v in rng.normal(0.0, 0.5, 3))
        measured = ControllerInput(0.3, PlantState(zs, vs, zu, vu), RoadSample(zr, vr), 1.7)
        value = law.state_feedback(zs, vs, zu, vu, zr)
        assert law.command(0.001, measured) == value
        assert value == pytest.approx(formula(zs, vs, zu, vu, zr), rel=1e-12, abs=1e-9)


def test_laws_with_memory_or_time_have_no_state_feedback() -> None:
    """PID (integral, derivative filter) and the pneumatic laws (time, road rate) are not one."""
    without = set(CONTROLLER_TYPES) - set(FORMULAS)
    assert 'pid' in without and len(without) >= 3
    for law_type in without:
        law = make_controller(ControllerParams(type=law_type))
        assert not hasattr(law, 'state_feedback'), law_type
