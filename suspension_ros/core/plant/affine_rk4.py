"""The quarter car's RK4 step as one affine map, for the linear plant at a fixed step.

With the linear spring and damper and the tire in contact, the equations of motion of
:mod:`~suspension_ros.core.plant.quarter_car` are linear, ``x' = A x + B u(tau)``, with the inputs
held over the step as the plant holds them: ``u(tau) = [F_a, z_r + v_r tau, v_r]`` (the actuator
force constant, the road a first-order hold from its sample and rate). The static load ``W``
cancels in contact (``F_t - W = k_t (z_r - z_u) + c_t (v_r - v_u)``). Each RK4 stage is then
linear in the state and the inputs, and so is the step::

    x_k+1 = Phi x_k + Gamma [F_a, z_r, v_r]

``Phi = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24``; ``Gamma`` collects what the four stages make of
the inputs. Both are computed once, by running the RK4 stages on affine forms in 80-digit decimal
arithmetic (the float parameters taken exactly) and rounding each coefficient to the nearest
float once.

The step is evaluated in increments of the differences the forces depend on, ``d = z_s - z_u``,
``dv = v_s - v_u``, ``e = z_r - z_u``, ``ev = v_r - v_u``: a common shift of all heights changes no
force, and a common velocity V adds ``V h`` to each height, so ::

    z_s += h v_u + a . r      v_s += b . r      z_u += h v_u + c . r      v_u += g . r

with ``r = [d, dv, e, ev, F_a]`` (``h v_u`` is the coefficient computed, which is h). That is 22
multiplications and 26 additions, about half of the four derivative evaluations of the
stage-by-stage RK4, equal to it in exact arithmetic (the floats differ at round-off only), and
like RK4 it adds a small increment to the state.

Tire lift-off (the clamp of the tire force at 0) makes a step nonlinear only when a stage's tire
force would be negative. The stage tire forces ``T_i`` (i = 1..4) are affine too, and depend on
the same differences: ``T_i = T_1 + delta_i . r`` with ``T_1 = W + k_t e + c_t ev``. With ``n_j =
max_i |delta_ij|`` (the deltas are O(h)), ``T_1 >= margin + sum_j n_j |r_j|`` guarantees every
``T_i >= margin > 0``: the clamp cannot act and the affine step is exact. Steps that fail this
cheap sufficient test (the tire near or past lift-off) take the stage-by-stage RK4 of the plant.
``margin`` (1e-9 of the static load) covers the round-off of the test itself.

The quarter-car plant (:meth:`QuarterCar.step <suspension_ros.core.plant.quarter_car.QuarterCar
.step>`, what the plant node calls) and the offline loop's fast path
(:mod:`suspension_ros.core.offline.fast_loop`) both step through :meth:`AffineRk4Step.advance`,
so the node graph and ``suspension-sim`` do the same float operations in the same order.
"""

from __future__ import annotations

from collections.abc import Callable
from decimal import Decimal, localcontext
from math import inf, isfinite, nextafter
from typing import Any

from suspension_ros.core.errors import NonFiniteInput, NonFiniteResult
from suspension_ros.core.plant.params import QuarterCarParams

#: The state tuple (z_s m, v_s m/s, z_u m, v_u m/s).
State = tuple[float, float, float, float]
#: The plant's stage-by-stage RK4: (state, h s, z_r m, v_r m/s, F_a N) -> new state, unchecked.
StageStep = Callable[[State, float, float, float, float], State]

STATE_NAMES = (
    'sprung_position_m',
    'sprung_velocity_m_s',
    'unsprung_position_m',
    'unsprung_velocity_m_s',
)
#: Where the plant's input and result errors say they come from (the same on both paths).
WHERE = 'QuarterCar.step'
#: Significant digits of the matrices' arithmetic (a float has 17): each entry is the exact
#: result to ~1e-80 relative, rounded to the nearest float once.
DIGITS = 80
#: The lift-off test's margin, as a fraction of the static tire load (covers its round-off).
LIFT_OFF_MARGIN = 1e-9

#: The affine forms below are over y = [z_s, v_s, z_u, v_u, F_a, z_r, v_r].
_N = 7
_ZS, _VS, _ZU, _VU, _FA, _ZR, _VR = range(_N)
_Form = list[Decimal]


def _unit(j: int) -> _Form:
    form = [Decimal(0)] * _N
    form[j] = Decimal(1)
    return form


def _add(a: _Form, b: _Form, s: Decimal | int = 1) -> _Form:
    """``a + s b`` (zero terms skipped: most coefficients are 0)."""
    return [ai + s * bi if bi else ai for ai, bi in zip(a, b)]


def _scale(a: _Form, s: Decimal) -> _Form:
    return [s * ai if ai else ai for ai in a]


class _ExactModel:
    """The contact model's derivative and tire force on affine forms, in 80-digit decimals."""

    def __init__(self, p: QuarterCarParams) -> None:
        self.ms = Decimal(p.sprung_mass_kg)
        self.mu = Decimal(p.unsprung_mass_kg)
        self.ks = Decimal(p.spring_stiffness_n_per_m)
        self.cs = Decimal(p.damping_n_s_per_m)
        self.kt = Decimal(p.tire_stiffness_n_per_m)
        self.ct = Decimal(p.tire_damping_n_s_per_m)

    def tire_minus_load(self, x: list[_Form], zr: _Form) -> _Form:
        """``F_t - W = k_t (z_r - z_u) + c_t (v_r - v_u)`` in contact."""
        vr = _unit(_VR)
        return _add(_scale(_add(zr, x[2], -1), self.kt), _add(vr, x[3], -1), self.ct)

    def derivative(self, x: list[_Form], zr: _Form) -> list[_Form]:
        zs, vs, zu, vu = x
        f_susp = _add(
            _add(_scale(_add(zs, zu, -1), -self.ks), _add(vs, vu, -1), -self.cs),
            _unit(_FA),
        )
        wheel = _add(self.tire_minus_load(x, zr), f_susp, -1)
        return [vs, _scale(f_susp, 1 / self.ms), vu, _scale(wheel, 1 / self.mu)]


def _exact_step(p: QuarterCarParams, h: Decimal) -> tuple[list[_Form], list[_Form]]:
    """(new state, stage tire forces minus W) of one RK4 step, as affine forms over y."""
    model = _ExactModel(p)
    x = [_unit(_ZS), _unit(_VS), _unit(_ZU), _unit(_VU)]
    zr0, vr = _unit(_ZR), _unit(_VR)
    road = [_add(zr0, vr, c * h) for c in (Decimal(0), Decimal('0.5'), Decimal('0.5'), Decimal(1))]
    stage_x = [x]
    k = [model.derivative(x, road[0])]
    for c, r in ((Decimal('0.5'), road[1]), (Decimal('0.5'), road[2]), (Decimal(1), road[3])):
        xi = [_add(xj, kj, c * h) for xj, kj in zip(x, k[-1])]
        stage_x.append(xi)
        k.append(model.derivative(xi, r))
    weights = (Decimal(1), Decimal(2), Decimal(2), Decimal(1))
    new = []
    for i in range(4):
        increment = [Decimal(0)] * _N
        for w, ki in zip(weights, k):
            increment = _add(increment, ki[i], w)
        new.append(_add(x[i], increment, h / 6))
    tires = [model.tire_minus_load(xi, ri) for xi, ri in zip(stage_x, road)]
    return new, tires


def affine_rk4_matrices(
    p: QuarterCarParams, dt_s: float
) -> tuple[tuple[tuple[float, ...], ...], tuple[tuple[float, ...], ...]]:
    """``Phi`` (4 x 4) and ``Gamma`` (4 x 3) of one RK4 step, ``x_k+1 = Phi x_k + Gamma u``.

    The linear contact model (tire damping included, lift-off ignored), ``dt_s`` in s; state
    order ``[z_s, v_s, z_u, v_u]``, inputs ``u = [F_a N, z_r m, v_r m/s]``; each entry the exact
    result (to 80 digits) rounded to the nearest float. For analysis and tests: the step itself
    uses the same map in increments (:class:`AffineRk4Step`).
    """
    with localcontext() as ctx:
        ctx.prec = DIGITS
        new, _ = _exact_step(p, Decimal(dt_s))
        phi = tuple(tuple(float(c) for c in row[:4]) for row in new)
        gamma = tuple(tuple(float(c) for c in row[4:]) for row in new)
    return phi, gamma


def _relative(form: _Form) -> tuple[Decimal, Decimal, list[Decimal]]:
    """A form over y in the coordinates ``z_u, v_u, [d, dv, e, ev, F_a]``.

    ``d = z_s - z_u``, ``dv = v_s - v_u``, ``e = z_r - z_u``, ``ev = v_r - v_u``: substitutes
    ``z_s = z_u + d``, ``v_s = v_u + dv``, ``z_r = z_u + e``, ``v_r = v_u + ev``. Returns (the
    ``z_u`` coefficient, the ``v_u`` coefficient, the five others).
    """
    c = form
    return (
        c[_ZS] + c[_ZU] + c[_ZR],
        c[_VS] + c[_VU] + c[_VR],
        [c[_ZS], c[_VS], c[_ZR], c[_VR], c[_FA]],
    )


def increment_coefficients(
    p: QuarterCarParams, dt_s: float
) -> tuple[tuple[tuple[float, ...], ...], tuple[float, ...]]:
    """The step in increments, and the lift-off test's weights (module docstring).

    Returns ``rows`` and ``weights``. ``rows[i]`` gives the increment of state ``i`` (order
    ``[z_s, v_s, z_u, v_u]``) over one step as a combination of ``[v_u, d, dv, e, ev, F_a]``
    (``d = z_s - z_u``, ``dv = v_s - v_u``, ``e = z_r - z_u``, ``ev = v_r - v_u``); the velocity
    rows have 0 for ``v_u``. ``weights`` ``[n_d, n_dv, n_e, n_ev, n_F]`` bound ``|T_i - T_1|``,
    i = 2..4, by ``sum n_j |r_j|`` (N per unit, rounded up).

    The forces depend on differences only, so a common shift of the three heights changes no
    increment, and a common velocity shift V moves each height by V h: the ``z_u`` coefficients
    vanish and the ``v_u`` ones are h and 0. Checked here to 60 digits.
    """
    with localcontext() as ctx:
        ctx.prec = DIGITS
        h = Decimal(dt_s)
        new, tires = _exact_step(p, h)
        tiny = Decimal(10) ** -60
        rows = []
        for i, form in enumerate(new):
            zu, vu, rest = _relative(_add(form, _unit(i), -1))
            expected_vu = h if i in (0, 2) else Decimal(0)
            if abs(zu) > tiny or abs(vu - expected_vu) > tiny * h:
                raise ArithmeticError(
                    f'increment_coefficients: state {STATE_NAMES[i]}: z_u coefficient {zu}, v_u '
                    f'coefficient {vu}: the translation invariance failed'
                )
            velocity = [float(vu)] if i in (0, 2) else []
            rows.append(tuple(velocity + [float(c) for c in rest]))
        weights = []
        deltas = [_relative(_add(t, tires[0], -1)) for t in tires[1:]]
        if any(
            abs(zu) > tiny * Decimal(p.tire_stiffness_n_per_m) or abs(vu) > tiny
            for zu, vu, _ in deltas
        ):
            raise ArithmeticError(
                'increment_coefficients: the stage tire forces are not invariant'
            )
        for j in range(5):
            m = max(abs(rest[j]) for _, _, rest in deltas)
            value = float(m)
            if Decimal(value) < m:  # round up: the bound must not be smaller than the exact one
                value = nextafter(value, inf)
            weights.append(value)
    return tuple(rows), tuple(weights)


class AffineRk4Step:
    """One RK4 step of the linear quarter car at ``dt_s`` as an affine map (module docstring).

    Parameters
    ----------
    params : QuarterCarParams
        A plant with the linear spring and damper (the caller checks; the map ignores the
        nonlinear elements).
    dt_s : float
        The step the map is for, s (finite, > 0).
    stages : callable
        The plant's stage-by-stage RK4, taken where the lift-off test fails.
    """

    def __init__(self, params: QuarterCarParams, dt_s: float, stages: StageStep) -> None:
        if not (isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f'AffineRk4Step: dt_s = {dt_s!r} s, must be finite and > 0')
        self.dt_s = dt_s
        self.rows, self.bound_weights = increment_coefficients(params, dt_s)
        self.lift_off = params.tire_lift_off
        self._stages = stages
        self._w = params.static_tire_load_n
        self._kt = params.tire_stiffness_n_per_m
        self._ct = params.tire_damping_n_s_per_m
        self._margin = LIFT_OFF_MARGIN * self._w
        #: Steps taken stage by stage because the lift-off test failed (for tests and analysis).
        self.stage_steps = 0
        self.advance = self._build_advance()

    @property
    def constants(self) -> tuple[float, ...]:
        """The floats :attr:`advance` steps with, for loops that write the step out.

        In order: the increment rows ``a0 .. a5`` (z_s), ``b1 .. b5`` (v_s), ``c0 .. c5`` (z_u),
        ``e1 .. e5`` (v_u) of :attr:`rows`, the lift-off test's weights ``n_d, n_dv, n_e, n_ev,
        n_F`` (:attr:`bound_weights`), the static tire load ``W`` N, ``k_t`` N/m, ``c_t`` N*s/m
        and the test's margin N; 31 floats. Whether the test applies is :attr:`lift_off`.
        """
        # As floats (a parameter given as an int multiplies exactly as its float does), so a
        # compiled loop sees one type.
        return tuple(
            float(c)
            for c in (
                *self.rows[0],
                *self.rows[1],
                *self.rows[2],
                *self.rows[3],
                *self.bound_weights,
                self._w,
                self._kt,
                self._ct,
                self._margin,
            )
        )

    def __getstate__(self) -> dict[str, Any]:
        # The closure is rebuilt from the coefficients: a copy or an unpickled plant steps with
        # its own stage fallback and counter, not the original's.
        state = dict(self.__dict__)
        del state['advance']
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.advance = self._build_advance()

    def _build_advance(self) -> Callable[..., State]:
        """The step as a closure over plain floats (local names: the cheapest lookups)."""
        (a0, a1, a2, a3, a4, a5), (b1, b2, b3, b4, b5) = self.rows[0], self.rows[1]
        (c0, c1, c2, c3, c4, c5), (e1, e2, e3, e4, e5) = self.rows[2], self.rows[3]
        n_d, n_dv, n_e, n_ev, n_fa = self.bound_weights
        w, kt, ct, margin, h = self._w, self._kt, self._ct, self._margin, self.dt_s
        lift_off, stages, owner = self.lift_off, self._stages, self

        def advance(
            zs: float, vs: float, zu: float, vu: float, fa: float, zr: float, vr: float
        ) -> State:
            """The state after one step from ``(z_s, v_s, z_u, v_u)`` with the inputs held.

            Raises NonFiniteInput for a non-finite road height, road rate or actuator force, and
            NonFiniteResult if the new state would not be finite; nothing is kept either way.
            """
            # One test for the three inputs: a sum is finite only if every term is (a sum of
            # finite terms that overflows is told apart by the exact test).
            if not isfinite(zr + vr + fa):
                _check_inputs(h, zr, vr, fa)
            d = zs - zu
            dv = vs - vu
            e = zr - zu
            ev = vr - vu
            if lift_off and (
                w + kt * e + ct * ev
                < margin
                + n_d * abs(d)
                + n_dv * abs(dv)
                + n_e * abs(e)
                + n_ev * abs(ev)
                + n_fa * abs(fa)
            ):
                owner.stage_steps += 1
                new = stages((zs, vs, zu, vu), h, zr, vr, fa)
            else:
                new = (
                    zs + (a0 * vu + a1 * d + a2 * dv + a3 * e + a4 * ev + a5 * fa),
                    vs + (b1 * d + b2 * dv + b3 * e + b4 * ev + b5 * fa),
                    zu + (c0 * vu + c1 * d + c2 * dv + c3 * e + c4 * ev + c5 * fa),
                    vu + (e1 * d + e2 * dv + e3 * e + e4 * ev + e5 * fa),
                )
            a, b, c, g = new
            if not isfinite(a + b + c + g):
                check_result(new)
            return new

        return advance


def _check_inputs(dt_s: float, zr: float, vr: float, fa: float) -> None:
    """Raise NonFiniteInput naming the first non-finite input (as the plant's step orders them)."""
    values = (
        ('dt_s', dt_s),
        ('road_height_m', zr),
        ('road_rate_m_s', vr),
        ('actuator_force_n', fa),
    )
    if not all(isfinite(v) for _, v in values):
        raise NonFiniteInput.first_of(WHERE, values)


def check_result(new: State) -> None:
    """Raise NonFiniteResult naming the first non-finite value of a new state (else nothing)."""
    if not all(isfinite(v) for v in new):
        # Finite inputs of absurd size (1e300 N) overflow RK4; the caller keeps its last state.
        raise NonFiniteResult.first_of(WHERE, tuple(zip(STATE_NAMES, new)))
