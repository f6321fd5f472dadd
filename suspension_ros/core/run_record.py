"""The time series of one run, as arrays.

What the offline loop produces and a bag reader returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

#: Channels of a run, each an array of shape (N,), SI units as in the names.
CHANNELS = (
    'time_s',
    'road_height_m',
    'road_rate_m_s',
    'sprung_position_m',
    'sprung_velocity_m_s',
    'unsprung_position_m',
    'unsprung_velocity_m_s',
    'suspension_force_n',
    'tire_force_n',
    'body_acceleration_m_s2',
    'command_n',
    'actuator_force_n',
    'actuator_demand_n',
)


@dataclass
class RunRecord:
    """One run, sampled at the loop steps t_k = k * dt (k = 0 .. N-1).

    Row k holds the plant state and outputs at t_k, the road sample at t_k, the command computed
    from them, and the actuator force applied over [t_k, t_k+1]. ``body_acceleration_m_s2``
    excludes gravity; ``tire_force_n`` is the total contact force (static load at rest).
    """

    time_s: np.ndarray
    road_height_m: np.ndarray
    road_rate_m_s: np.ndarray
    sprung_position_m: np.ndarray
    sprung_velocity_m_s: np.ndarray
    unsprung_position_m: np.ndarray
    unsprung_velocity_m_s: np.ndarray
    suspension_force_n: np.ndarray
    tire_force_n: np.ndarray
    body_acceleration_m_s2: np.ndarray
    command_n: np.ndarray
    actuator_force_n: np.ndarray
    actuator_demand_n: np.ndarray
    #: Static tire load W = (m_s + m_u) g, N; None when unknown (e.g. a foreign bag).
    static_tire_load_n: float | None = None
    #: Free text describing where the record came from (scenario file, bag path).
    label: str = ''
    extra: dict[str, str] = field(default_factory=dict)
    #: The actuator's own channels by name (``mass_flow_kg_s``, ``valve_opening``,
    #: ``spool_position`` ...), shape (N,): what ``ActuatorOutput.channels`` reported at each step
    #: (:func:`~suspension_ros.core.closed_loop.simulate`, a bag's ``actuator/state``).
    actuator_channels: dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.time_s.shape[0])

    @property
    def deflection_m(self) -> np.ndarray:
        """Suspension deflection (travel) z_s - z_u, m, shape (N,)."""
        return self.sprung_position_m - self.unsprung_position_m

    @classmethod
    def empty(cls, n: int) -> 'RunRecord':
        """A record of ``n`` rows of zeros, to be filled in place."""
        return cls(**{name: np.zeros(n) for name in CHANNELS})

    def channels(self) -> dict[str, np.ndarray]:
        """Channel name -> array."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name in CHANNELS}
