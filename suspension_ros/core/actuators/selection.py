"""Actuator parameters (the ``actuator`` node section) and the factory that selects a model."""

from __future__ import annotations

from dataclasses import dataclass

from suspension_ros.core.actuators.base import Actuator
from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.actuators.semi_active import COMMAND_MODES, SemiActiveDamper
from suspension_ros.core.errors import ParameterError
from suspension_ros.core.parameters import param

ACTUATOR_TYPES = ('ideal', 'semi_active')


@dataclass(frozen=True)
class ActuatorParams:
    """Actuator parameters; each model reads the fields it needs."""

    type: str = param('ideal', '-', 'actuator model', choices=ACTUATOR_TYPES)
    time_constant_s: float = param(0.005, 's', 'first-order lag time constant (0: no lag)', min=0.0, max=10.0)
    max_force_n: float = param(5000.0, 'N', 'force saturation, symmetric', min=0.0, max=1e7)
    max_force_rate_n_per_s: float = param(1.0e6, 'N/s', 'force rate limit', min=1e-6, max=1e12)
    # semi_active: a variable damper F = -c (v_s - v_u), c_min <= c <= c_max.
    c_min_n_s_per_m: float = param(
        300.0, 'N*s/m', 'semi_active: lowest damping coefficient c_min', min=0.0, max=1e7
    )
    c_max_n_s_per_m: float = param(
        4000.0, 'N*s/m', 'semi_active: highest damping coefficient c_max', min=0.0, max=1e7
    )
    damping_time_constant_s: float = param(
        0.01, 's', 'semi_active: first-order lag of the damping coefficient (valve response; 0: no lag)',
        min=0.0, max=10.0,
    )
    command_mode: str = param(
        'force', '-',
        'semi_active: what the command is: force (N; the damper sets the nearest c) or damping_coefficient (N*s/m)',
        choices=COMMAND_MODES,
    )

    def check(self, where: str) -> None:
        """Cross-parameter check of the model in use: a semi-active damper needs c_min <= c_max."""
        if self.type == 'semi_active' and not self.c_min_n_s_per_m <= self.c_max_n_s_per_m:
            raise ParameterError(
                f'{where}: c_min_n_s_per_m = {self.c_min_n_s_per_m!r} N*s/m is above c_max_n_s_per_m = '
                f'{self.c_max_n_s_per_m!r} N*s/m; need c_min <= c_max'
            )


def make_actuator(p: ActuatorParams) -> Actuator:
    """Build the actuator model that ``p.type`` selects."""
    if p.type == 'ideal':
        return IdealActuator(p)
    if p.type == 'semi_active':
        return SemiActiveDamper(p)
    raise ParameterError(f'actuator: type = {p.type!r}: allowed: {", ".join(ACTUATOR_TYPES)}')
