"""Two-degree-of-freedom quarter-car plant with gravity and tire lift-off.

Coordinates (SI, z up): ``z_s`` body and ``z_u`` wheel displacement from *static equilibrium*,
``z_r`` road height. The suspension deflection is ``d = z_s - z_u`` (extension positive). With the
static preload carried by the spring, the equations of motion are::

    m_s * a_s = F_susp - 0           F_susp = -k_s d - c_s (v_s - v_u) + F_a
    m_u * a_u = -F_susp + F_t - W    W      = (m_s + m_u) g   (static tire load)
    F_t       = max(0, W + k_t (z_r - z_u) + c_t (v_r - v_u))     if lift-off is on

``F_susp`` is the dynamic force the suspension exerts on the body (the static preload m_s g
balances gravity and is left out); ``F_a`` is the actuator force, positive when it pushes body
and wheel apart. ``F_t`` is the *total* compressive tire contact force: the tire never pulls the
wheel down, so when the total would be negative the wheel is airborne and ``F_t = 0``. Gravity
acts on the airborne wheel through ``W``; in contact, ``W`` cancels the static part of ``F_t``.

Integration is classical RK4 at the step it is given, inputs held over the step: the actuator
force constant (zero-order hold, as the node graph delivers it) and the road as a first-order
hold built from its sample and rate, ``z_r(t_k + tau) = z_r,k + v_r,k tau``, so that road height
and road rate stay consistent inside the step. RK4 because the loop is fixed-step (the node graph
and the offline run must take identical steps), explicit (each step costs four cheap derivative
evaluations, well inside a 1 ms budget in Python), fourth-order accurate, and stable up to
``omega * dt ~ 2.8``; the wheel-hop mode of a car (~10 Hz) at dt = 1 ms has ``omega * dt ~ 0.06``.
For the linear plant at the loop's step (``time_step_s``), RK4 is one affine map of the state and
the held inputs, computed once (:mod:`~suspension_ros.core.plant.affine_rk4`); steps where the
tire may lift off take the four stages.

Nonlinear elements (:mod:`suspension_ros.core.elements`, selected by parameters): the linear
spring and damper terms generalise to::

    F_susp = F_spring(d) + F_damper(v) + F_stops(d, v) + F_friction(v) + F_a,   v = v_s - v_u

with ``F_spring`` linear, tabulated or a polytropic gas spring, ``F_damper`` linear, bilinear
(rebound/compression) or tabulated, progressive bump stops at both ends of the travel and smoothed
Coulomb friction. Every element is zero at ``d = 0, v = 0``, so the static equilibrium stays at
the origin. The choice is made once, at construction: the linear configuration (the default) runs
the original linear expression, and only a nonlinear one pays for the element calls.

Inputs are checked before they are integrated: a NaN or infinite ``dt``, road sample, road rate
or actuator force raises :class:`~suspension_ros.core.errors.NonFiniteInput` and the state stays
as it was (one NaN integrated once would stay in the state for ever; the caller treats the input
as missing). A step whose finite inputs are so large that the new state would overflow raises
:class:`~suspension_ros.core.errors.NonFiniteResult` and commits nothing. ``set_state`` refuses a
non-finite state the same way.
"""

from __future__ import annotations

from math import isfinite

import numpy as np

from suspension_ros.core.errors import NonFiniteInput, ParameterError
from suspension_ros.core.plant.affine_rk4 import WHERE, AffineRk4Step, check_result
from suspension_ros.core.plant.factory import make_elements
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.plant.state import ElementForces, PlantOutputs, PlantState


class QuarterCar:
    """The plant. Holds the state; :meth:`step` integrates it over one step of any length.

    Parameters
    ----------
    params : QuarterCarParams
        Validated parameters.
    time_step_s : float, optional
        The loop's step, s. With it, a linear plant takes steps of exactly this length through
        :class:`~suspension_ros.core.plant.affine_rk4.AffineRk4Step` (RK4 as one affine map,
        equal to the stage-by-stage RK4 to round-off); steps of any other length, and every step
        of a plant with nonlinear elements, take the stage-by-stage RK4.

    Attributes
    ----------
    elements : SuspensionElements
        The spring, damper, bump stops and friction the parameters select (core/elements).
    affine : AffineRk4Step or None
        The affine step at ``time_step_s``; None without one or with nonlinear elements.
    """

    def __init__(self, params: QuarterCarParams, *, time_step_s: float | None = None) -> None:
        self.params = params
        p = params
        self._ms = p.sprung_mass_kg
        self._mu = p.unsprung_mass_kg
        self._ks = p.spring_stiffness_n_per_m
        self._cs = p.damping_n_s_per_m
        self._kt = p.tire_stiffness_n_per_m
        self._ct = p.tire_damping_n_s_per_m
        self._w = p.static_tire_load_n
        self._lift_off = p.tire_lift_off
        self._x = (p.initial_sprung_displacement_m, 0.0, p.initial_unsprung_displacement_m, 0.0)
        # Inputs held over the last step, used to evaluate forces and accelerations at the
        # current state (the left limit at t_k, what a sensor sampled at t_k reads). Before the
        # first step the road is flat and the actuator idle.
        self._held_road = (0.0, 0.0)
        self._held_force = 0.0
        self._held_since_s = 0.0
        self.elements = make_elements(p)
        # Pick the force law once: the linear configuration keeps the class's linear _forces (the
        # hot path is unchanged, bit for bit); any nonlinear element
        # switches this instance to the element sum.
        if not self.elements.is_linear:
            self._spring_force = self.elements.spring.force_n
            self._damper_force = self.elements.damper.force_n
            self._extra_forces = self.elements.extra_forces
            self._forces = self._forces_elements  # type: ignore[method-assign]
        # The linear plant at the loop's step: RK4 as one affine map (core/plant/affine_rk4.py),
        # the one the offline loop's fast path steps through too.
        self.affine: AffineRk4Step | None = None
        if time_step_s is not None and self.elements.is_linear:
            self.affine = AffineRk4Step(p, time_step_s, self._rk4)
        self._affine_dt_s = None if self.affine is None else self.affine.dt_s

    @property
    def state(self) -> PlantState:
        """Current state."""
        return PlantState(*self._x)

    @property
    def state_tuple(self) -> tuple[float, float, float, float]:
        """Current state as ``(z_s m, v_s m/s, z_u m, v_u m/s)``."""
        return self._x

    @property
    def held_inputs(self) -> tuple[float, float, float, float]:
        """What the last step held: road height m, road rate m/s, actuator force N, its length s.

        All 0 before the first step (the flat road, the idle actuator); :meth:`outputs` reads them.
        """
        zr, vr = self._held_road
        return zr, vr, self._held_force, self._held_since_s

    def set_state(self, state: PlantState) -> None:
        """Overwrite the state (for tests and initial conditions).

        NonFiniteInput for a non-finite field.
        """
        values = (
            ('state.sprung_position_m', state.sprung_position_m),
            ('state.sprung_velocity_m_s', state.sprung_velocity_m_s),
            ('state.unsprung_position_m', state.unsprung_position_m),
            ('state.unsprung_velocity_m_s', state.unsprung_velocity_m_s),
        )
        if not all(isfinite(v) for _, v in values):
            raise NonFiniteInput.first_of('QuarterCar.set_state', values)
        self._x = (
            state.sprung_position_m,
            state.sprung_velocity_m_s,
            state.unsprung_position_m,
            state.unsprung_velocity_m_s,
        )

    def _forces(
        self, x: tuple[float, float, float, float], zr: float, vr: float, fa: float
    ) -> tuple[float, float]:
        zs, vs, zu, vu = x
        f_susp = -self._ks * (zs - zu) - self._cs * (vs - vu) + fa
        f_tire = self._w + self._kt * (zr - zu) + self._ct * (vr - vu)
        if self._lift_off and f_tire < 0.0:
            f_tire = 0.0
        return f_susp, f_tire

    def _forces_elements(
        self, x: tuple[float, float, float, float], zr: float, vr: float, fa: float
    ) -> tuple[float, float]:
        zs, vs, zu, vu = x
        d = zs - zu
        v = vs - vu
        f_susp = self._spring_force(d) + self._damper_force(v) + fa
        for extra in self._extra_forces:
            f_susp += extra(d, v)
        f_tire = self._w + self._kt * (zr - zu) + self._ct * (vr - vu)
        if self._lift_off and f_tire < 0.0:
            f_tire = 0.0
        return f_susp, f_tire

    def _derivative(
        self, x: tuple[float, float, float, float], zr: float, vr: float, fa: float
    ) -> tuple[float, float, float, float]:
        f_susp, f_tire = self._forces(x, zr, vr, fa)
        return (x[1], f_susp / self._ms, x[3], (f_tire - f_susp - self._w) / self._mu)

    def derivative(
        self,
        state: PlantState,
        road_height_m: float,
        road_rate_m_s: float,
        actuator_force_n: float,
    ) -> np.ndarray:
        """Time derivative of ``[z_s, v_s, z_u, v_u]``, shape (4,), SI (for tests and analysis)."""
        x = (
            state.sprung_position_m,
            state.sprung_velocity_m_s,
            state.unsprung_position_m,
            state.unsprung_velocity_m_s,
        )
        return np.array(self._derivative(x, road_height_m, road_rate_m_s, actuator_force_n))

    def outputs(self) -> PlantOutputs:
        """Forces and accelerations at the current state, inputs held as over the last step."""
        zr0, vr = self._held_road
        f_susp, f_tire = self._forces(self._x, zr0 + vr * self._held_since_s, vr, self._held_force)
        return PlantOutputs(
            suspension_force_n=f_susp,
            tire_force_n=f_tire,
            body_acceleration_m_s2=f_susp / self._ms,
            unsprung_acceleration_m_s2=(f_tire - f_susp - self._w) / self._mu,
        )

    def outputs_along(
        self,
        zs: np.ndarray,
        vs: np.ndarray,
        zu: np.ndarray,
        vu: np.ndarray,
        zr: np.ndarray,
        vr: np.ndarray,
        fa: np.ndarray,
        h: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`outputs` along a run: suspension force N, tire force N, body acceleration m/s^2.

        Row k: the state ``zs, vs, zu, vu`` (m, m/s) at t_k and the inputs held over the step
        that led there, road height ``zr`` (m) and rate ``vr`` (m/s) at its start, actuator
        force ``fa`` (N), its length ``h`` (s); all arrays of one shape. The linear plant only
        (ValueError otherwise). Elementwise IEEE arithmetic in the order of :meth:`_forces` and
        :meth:`outputs`, so each element is the float :meth:`outputs` gives at that step.
        """
        if not self.elements.is_linear:
            raise ValueError(
                'QuarterCar.outputs_along: the linear plant only (nonlinear elements)'
            )
        f_susp = -self._ks * (zs - zu) - self._cs * (vs - vu) + fa
        f_tire = self._w + self._kt * ((zr + vr * h) - zu) + self._ct * (vr - vu)
        if self._lift_off:
            f_tire = np.where(f_tire < 0.0, 0.0, f_tire)
        return f_susp, f_tire, f_susp / self._ms

    def element_forces(self) -> ElementForces:
        """The suspension force on the body at the current state.

        Split by element (for analysis).
        """
        s = self.state
        d, v = s.deflection_m, s.deflection_rate_m_s
        e = self.elements
        return ElementForces(
            spring_n=e.spring.force_n(d),
            damper_n=e.damper.force_n(v),
            bump_stop_n=e.bump_stops.force_n(d, v) if e.bump_stops is not None else 0.0,
            friction_n=e.friction.force_n(d, v) if e.friction is not None else 0.0,
            actuator_n=self._held_force,
        )

    def step(
        self, dt_s: float, road_height_m: float, road_rate_m_s: float, actuator_force_n: float
    ) -> PlantState:
        """Integrate over ``dt_s`` with the given inputs held (see module docstring); new state.

        Raises NonFiniteInput (state unchanged) if ``dt_s`` (s), ``road_height_m`` (m),
        ``road_rate_m_s`` (m/s) or ``actuator_force_n`` (N) is NaN or infinite, NonFiniteResult
        (state unchanged) if the step would overflow the state.
        """
        zr, vr, fa = road_height_m, road_rate_m_s, actuator_force_n
        if dt_s == self._affine_dt_s:
            # The prepared step (finite, > 0): the affine map checks the inputs and the result.
            new = self.affine.advance(*self._x, fa, zr, vr)  # type: ignore[union-attr]
        else:
            if not (isfinite(fa) and isfinite(zr) and isfinite(vr) and isfinite(dt_s)):
                raise NonFiniteInput.first_of(
                    WHERE,
                    (
                        ('dt_s', dt_s),
                        ('road_height_m', zr),
                        ('road_rate_m_s', vr),
                        ('actuator_force_n', fa),
                    ),
                )
            if not dt_s > 0.0:
                raise ParameterError(f'QuarterCar.step: dt_s = {dt_s!r} s, must be > 0')
            new = self._rk4(self._x, dt_s, zr, vr, fa)
            zs, vs, zu, vu = new
            if not (isfinite(zs) and isfinite(vs) and isfinite(zu) and isfinite(vu)):
                # Finite inputs of absurd size (1e300 N) overflow RK4; keep the last finite state.
                check_result(new)
        self._x = new
        self._held_road = (zr, vr)
        self._held_force = fa
        self._held_since_s = dt_s
        return self.state

    def _rk4(
        self, x: tuple[float, float, float, float], h: float, zr: float, vr: float, fa: float
    ) -> tuple[float, float, float, float]:
        """Classical RK4 stage by stage over ``h`` (s), inputs held; the new state, unchecked."""
        k1 = self._derivative(x, zr, vr, fa)
        xm = tuple(xi + 0.5 * h * ki for xi, ki in zip(x, k1))
        zr_mid = zr + 0.5 * h * vr
        k2 = self._derivative(xm, zr_mid, vr, fa)
        xm = tuple(xi + 0.5 * h * ki for xi, ki in zip(x, k2))
        k3 = self._derivative(xm, zr_mid, vr, fa)
        xe = tuple(xi + h * ki for xi, ki in zip(x, k3))
        k4 = self._derivative(xe, zr + h * vr, vr, fa)
        return tuple(  # type: ignore[return-value]
            xi + (h / 6.0) * (a + 2.0 * b + 2.0 * c + d)
            for xi, a, b, c, d in zip(x, k1, k2, k3, k4)
        )
