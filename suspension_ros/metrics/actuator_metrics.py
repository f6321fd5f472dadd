"""Actuator effort: force statistics, mechanical power and energy, air or oil consumed.

Sign convention (that of the plant): the actuator force F is positive when it pushes body and
wheel apart, and the deflection rate is ``v = v_s - v_u`` (extension positive). The mechanical
power the actuator delivers to the masses is ``P = F v``, W: positive when it drives the motion
(active work from the supply), negative when it absorbs it (a passive damper, F = -c v, always has
P = -c v^2 <= 0).

Energies, J, on the loop's one-step hold (the force F_k acts over [t_k, t_k + dt]): rectangle rule
``E = sum P_k dt``; positive ``E+ = sum max(P_k, 0) dt`` (delivered), negative
``E- = sum min(P_k, 0) dt`` (absorbed, <= 0) and net ``E+ + E-``.

Consumption: a pneumatic actuator reports a mass flow (kg/s, into the chamber positive) and a
hydraulic one a volume flow (m^3/s); the supply delivers only the inflow, so the air (kg) or oil
(m^3) consumed is ``sum max(q_k, 0) dt`` and the exhausted amount ``sum max(-q_k, 0) dt``.

Valve activity: a pneumatic actuator reports the valve opening acting on the chamber at each step
(``valve_opening``, after the solenoid delay; u > 0 to the supply, u < 0 to the exhaust, 0 shut).
An *opening* is a step at which the valve is open (u != 0) after a step at which it was shut (the
valve is taken as shut before the record's first step); the open fraction is the share of steps
with u != 0. Each opening is a switching cycle of a solenoid (seed 002's on/off pairs) and lets
air in or out: with the air consumed, what a law costs the valves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ros.metrics.validation import check_dt, signal_1d

__all__ = [
    'ActuatorAccumulator',
    'ActuatorEnergy',
    'Consumption',
    'ValveActivity',
    'actuator_energy',
    'actuator_power_w',
    'consumption',
    'force_statistics',
    'valve_activity',
]


def force_statistics(force_n: np.ndarray) -> tuple[float, float]:
    """``(rms, peak)`` of the actuator force (N,), N; peak = max |F|."""
    f = signal_1d(force_n, 'actuator force')
    return float(np.sqrt(np.mean(f * f))), float(np.max(np.abs(f)))


def actuator_power_w(force_n: np.ndarray, deflection_rate_m_s: np.ndarray) -> np.ndarray:
    """Mechanical power ``P = F (v_s - v_u)``, W, shape (N,)."""
    f = signal_1d(force_n, 'actuator force')
    v = signal_1d(deflection_rate_m_s, 'deflection rate')
    if f.shape != v.shape:
        raise ValueError(
            f'actuator power: force {f.shape} and deflection rate {v.shape} differ in shape'
        )
    return f * v


@dataclass(frozen=True)
class ActuatorEnergy:
    """Energy over the record, J (negative_j <= 0), and mean and peak power, W."""

    positive_j: float
    negative_j: float
    net_j: float
    mean_power_w: float
    peak_power_w: float


def actuator_energy(
    force_n: np.ndarray, deflection_rate_m_s: np.ndarray, dt_s: float
) -> ActuatorEnergy:
    """Positive, negative and net energy of the actuator over the record (rectangle rule, J)."""
    check_dt(dt_s)
    p = actuator_power_w(force_n, deflection_rate_m_s)
    e_pos = float(np.sum(np.maximum(p, 0.0)) * dt_s)
    e_neg = float(np.sum(np.minimum(p, 0.0)) * dt_s)
    return ActuatorEnergy(e_pos, e_neg, e_pos + e_neg, float(np.mean(p)), float(np.max(np.abs(p))))


@dataclass(frozen=True)
class Consumption:
    """Amount taken from the supply and amount exhausted: the flow's unit times s (kg or m^3)."""

    consumed: float
    exhausted: float


def consumption(flow: np.ndarray, dt_s: float) -> Consumption:
    """Air (flow in kg/s -> kg) or oil (m^3/s -> m^3) consumed: the integral of the inflow (N,)."""
    q = signal_1d(flow, 'flow')
    check_dt(dt_s)
    return Consumption(
        float(np.sum(np.maximum(q, 0.0)) * dt_s), float(np.sum(np.maximum(-q, 0.0)) * dt_s)
    )


@dataclass(frozen=True)
class ValveActivity:
    """How often the valve opened (shut -> open, a count), the share of steps it was open (-)."""

    openings: int
    open_fraction: float


def valve_activity(opening: np.ndarray) -> ValveActivity:
    """Openings and open fraction of a valve opening u (N,), - (0 shut; module docstring)."""
    u = signal_1d(opening, 'valve opening')
    is_open = u != 0.0
    was_open = np.concatenate(([False], is_open[:-1]))
    return ValveActivity(int(np.count_nonzero(is_open & ~was_open)), float(np.mean(is_open)))


class ActuatorAccumulator:
    """Force statistics, energies and consumption fed chunk by chunk (constant memory).

    Equal to :func:`force_statistics`, :func:`actuator_energy` and :func:`consumption` of the
    whole record (to round-off).
    """

    def __init__(self, dt_s: float) -> None:
        check_dt(dt_s)
        self.dt_s = dt_s
        self.n = 0
        self._sum_f2 = 0.0
        self._peak_f = 0.0
        self._e_pos = 0.0
        self._e_neg = 0.0
        self._peak_p = 0.0
        self._q_in = 0.0
        self._q_out = 0.0
        self.has_flow = False

    def add(
        self, force_n: np.ndarray, deflection_rate_m_s: np.ndarray, flow: np.ndarray | None = None
    ) -> None:
        """Next chunk: force (n,) N, deflection rate v_s - v_u (n,) m/s, flow (n,) kg/s or m^3/s.

        The flow is optional (None: no consumption counted for the chunk).
        """
        p = actuator_power_w(force_n, deflection_rate_m_s)
        f = np.asarray(force_n, dtype=float)
        self.n += f.size
        self._sum_f2 += float(np.sum(f * f))
        self._peak_f = max(self._peak_f, float(np.max(np.abs(f))))
        self._e_pos += float(np.sum(np.maximum(p, 0.0))) * self.dt_s
        self._e_neg += float(np.sum(np.minimum(p, 0.0))) * self.dt_s
        self._peak_p = max(self._peak_p, float(np.max(np.abs(p))))
        if flow is not None:
            c = consumption(flow, self.dt_s)
            self._q_in += c.consumed
            self._q_out += c.exhausted
            self.has_flow = True

    def force_statistics(self) -> tuple[float, float]:
        if self.n == 0:
            raise ValueError('ActuatorAccumulator: no samples added')
        return math.sqrt(self._sum_f2 / self.n), self._peak_f

    def energy(self) -> ActuatorEnergy:
        if self.n == 0:
            raise ValueError('ActuatorAccumulator: no samples added')
        net = self._e_pos + self._e_neg
        return ActuatorEnergy(
            self._e_pos, self._e_neg, net, net / (self.n * self.dt_s), self._peak_p
        )

    def consumption(self) -> Consumption | None:
        """Consumed and exhausted amounts, or None when no flow was given."""
        return Consumption(self._q_in, self._q_out) if self.has_flow else None
