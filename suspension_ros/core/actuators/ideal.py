"""Ideal force actuator: first-order lag, force saturation and rate limit.

Dynamics (force F, demand u, time constant tau)::

    u_sat = clip(u, -F_max, F_max)
    dF/dt = clip((u_sat - F) / tau, -R_max, R_max)      (tau = 0: F follows u_sat at rate R_max)

Per loop step the actuator advances over [t_k, t_k + dt] on the demand of step k (held) and
returns the force at t_k + dt; the plant holds that force over the same interval. The lag is
integrated exactly (exponential) where the rate limit is not active, so the result does not
depend on dt beyond the hold itself; where the rate limit binds, the force moves by R_max dt.

A NaN or infinite ``dt`` or demand raises :class:`~suspension_ros.core.errors.NonFiniteInput`
before the force is touched: ``min``/``max`` pass NaN through, so an unchecked NaN demand would
become the achieved force and stay there. An infinite demand would saturate cleanly, but it is
refused as well: no working controller asks for it, so it is a fault to report, not a value to use.
"""

from __future__ import annotations

from math import copysign, exp, isfinite

from suspension_ros.core.actuators.base import ActuatorOutput, input_error
from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.plant.state import PlantState


class IdealActuator:
    """First-order lag with saturation and rate limit; state is the achieved force (N)."""

    chambers: tuple[str, ...] = ()
    #: A force source: the stroke does not matter.
    needs_state = False

    def __init__(self, params: ActuatorParams) -> None:
        self.params = params
        self._force_n = 0.0
        self._max_force_n = params.max_force_n
        self._tau_s = params.time_constant_s
        self._rate_n_per_s = params.max_force_rate_n_per_s
        # The lag's decay exp(-dt / tau) and the rate limit's max move for the last dt: the same
        # values the expressions give, computed once per step length instead of once per step.
        self._dt_s = -1.0
        self._decay = 0.0
        self._max_move_n = 0.0

    @property
    def force_n(self) -> float:
        """Achieved force, N."""
        return self._force_n

    @property
    def idle(self) -> bool:
        """Whether the force is exactly +0.0 N: a demand of 0 N then keeps it there for ever.

        From f = +0.0 with u = 0.0: target 0.0, lagged 0.0 + 0.0 * decay = 0.0, move 0.0, force
        0.0 + 0.0 = +0.0, for every step length; :meth:`advance` returns (0.0, 0.0). The offline
        loop's fast path skips the actuator of a passive run on this.
        """
        return self._force_n == 0.0 and copysign(1.0, self._force_n) > 0.0

    def step(
        self, dt_s: float, demand_n: float, state: PlantState | None = None
    ) -> ActuatorOutput:
        """Advance over ``dt_s`` with ``demand_n`` held; returns the force at the end of the step.

        ``state`` is not used (an ideal force actuator does not depend on the stroke), so it is not
        checked either. Raises NonFiniteInput (force unchanged) for a non-finite ``dt_s`` or
        demand.
        """
        force, target = self.advance(dt_s, demand_n)
        return ActuatorOutput(force, target)

    def set_force(self, force_n: float) -> None:
        """Set the achieved force, N: to resume the actuator after steps taken elsewhere.

        The offline loop's kernels (:mod:`suspension_ros.core.offline.kernel`) advance the force
        on plain floats with :meth:`step_constants` and hand it back here.
        """
        self._force_n = force_n

    def step_constants(self, dt_s: float) -> tuple[float, bool, float, float]:
        """What :meth:`advance` uses for a step of ``dt_s`` s (finite, > 0).

        Returns (max force N, whether the lag acts (``time_constant_s > 0``), its decay
        ``exp(-dt / tau)`` (0.0 without lag), the rate limit's largest move over the step N):
        the very floats :meth:`advance` computes, so a loop written out on floats with them
        gives its results bit for bit.
        """
        if dt_s != self._dt_s:
            self._prepare(dt_s)
        return self._max_force_n, self._tau_s > 0.0, self._decay, self._max_move_n

    def _prepare(self, dt_s: float) -> None:
        self._decay = exp(-dt_s / self._tau_s) if self._tau_s > 0.0 else 0.0
        self._max_move_n = self._rate_n_per_s * dt_s
        self._dt_s = dt_s

    def advance(self, dt_s: float, demand_n: float) -> tuple[float, float]:
        """:meth:`step` without the output object: (force at the end of the step N, demand N).

        The demand returned is the saturated one. The offline loop's fast path calls this, the
        actuator node :meth:`step`: both the same float operations.
        """
        if not (isfinite(demand_n) and isfinite(dt_s)):
            raise input_error('IdealActuator.step', dt_s, demand_n)
        if dt_s != self._dt_s:
            self._prepare(dt_s)
        # min(max(u, -F_max), F_max) and min(max(move, -m), m) written out: the same result for
        # every float (max(a, b) is b if b > a else a, min(a, b) is b if b < a else a), without
        # four builtin calls.
        f_max = self._max_force_n
        target = -f_max if -f_max > demand_n else demand_n
        target = f_max if f_max < target else target
        f = self._force_n
        lagged = target + (f - target) * self._decay if self._tau_s > 0.0 else target
        move = lagged - f
        m = self._max_move_n
        move = -m if -m > move else move
        move = m if m < move else move
        self._force_n = f + move
        return self._force_n, target
