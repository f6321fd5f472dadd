"""The quarter car's RK4 step as one affine map, for the linear plant at a fixed step.

With the linear spring and damper and the tire in contact, the equations of motion of
:mod:`~suspension_ros.core.plant.quarter_car` are linear, ``x' = A x + B u(tau)``, with the inputs
held over the step as the plant holds them: ``u(tau) = [F_a, z_r + v_r tau, v_r]`` (the actuator
force constant, the road a first-order hold from its sample and rate). The static load ``W``
cancels in contact (``F_t - W = k_t (z_r - z_u) + c_t (v_r - v_u)``). Each RK4 stage is then
linear in the state and the inputs, and so is the step::

    x_k+1 = Phi x_k + Gamma [F_a, z_r, v_r]

``Phi = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24``; ``Gamma`` collects what the four stages make of
the inputs. Both are computed here once, by running the RK4 stages on linear forms in exact
rational arithmetic (:class:`fractions.Decimal`, the float parameters taken exactly) and rounding
each entry to the nearest float once. The step is then 28 multiplications and 24 additions, about
half of the four derivative evaluations of the stage-by-stage RK4, and equal to it in exact
arithmetic: the floats differ at round-off only.

Tire lift-off (the clamp of the tire force at 0) makes a step nonlinear only when a stage's tire
force would be negative. The stage tire forces ``T_i`` (i = 1..4) are affine in ``y = [z_s, v_s,
z_u, v_u, F_a, z_r, v_r]`` too: ``T_i = T_1 + delta_i . y``. With ``m_j = max_i |delta_ij|`` (the
deltas are O(h)), ``T_1 >= margin + sum_j m_j |y_j|`` guarantees every ``T_i >= margin > 0``: the
clamp cannot act and the affine step is exact. Steps that fail this cheap sufficient test (the
tire near or past lift-off) take the stage-by-stage RK4 of the plant. ``margin`` (1e-9 of the
static load) covers the round-off of the test itself.

The quarter-car plant (:meth:`QuarterCar.step <suspension_ros.core.plant.quarter_car.QuarterCar
.step>`, what the plant node calls) and the offline loop's fast path
(:mod:`suspension_ros.core.offline.fast_loop`) both step through :meth:`AffineRk4Step.advance`,
so the node graph and ``suspension-sim`` do the same float operations in the same order.
"""

from __future__ import annotations

from collections.abc import Callable
from decimal import Decimal, localcontext
from math import inf, isfinite, nextafter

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
) -> tuple[tuple[tuple[float, ...], ...], tuple[tuple[float, ...], ...], tuple[float, ...]]:
    """``Phi`` (4 x 4), ``Gamma`` (4 x 3) and the lift-off bound's weights (7) of one RK4 step.

    The linear contact model (tire damping included, lift-off ignored), ``dt_s`` in s. ``Phi``
    and ``Gamma`` (inputs ``[F_a N, z_r m, v_r m/s]``) in state order ``[z_s, v_s, z_u, v_u]``,
    each entry the exact result (to 80 digits) rounded to the nearest float. The weights ``m_j >=
    max_i |T_i - T_1|_j`` over the stages, for ``y = [z_s, v_s, z_u, v_u, F_a, z_r, v_r]`` (N per
    unit of each), rounded up.
    """
    with localcontext() as ctx:
        ctx.prec = DIGITS
        new, tires = _exact_step(p, Decimal(dt_s))
        return _rounded(new, tires)


def _rounded(
    new: list[_Form], tires: list[_Form]
) -> tuple[tuple[tuple[float, ...], ...], tuple[tuple[float, ...], ...], tuple[float, ...]]:
    phi = tuple(tuple(float(c) for c in row[:4]) for row in new)
    gamma = tuple(tuple(float(c) for c in row[4:]) for row in new)
    weights = []
    for j in range(_N):
        m = max(abs(t[j] - tires[0][j]) for t in tires[1:])
        value = float(m)
        if Decimal(value) < m:  # round up: the bound must not be smaller than the exact one
            value = nextafter(value, inf)
        weights.append(value)
    return phi, gamma, tuple(weights)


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
        self.phi, self.gamma, self.bound_weights = affine_rk4_matrices(params, dt_s)
        self.lift_off = params.tire_lift_off
        self._stages = stages
        self._w = params.static_tire_load_n
        self._kt = params.tire_stiffness_n_per_m
        self._ct = params.tire_damping_n_s_per_m
        self._margin = LIFT_OFF_MARGIN * self._w
        #: Steps taken stage by stage because the lift-off test failed (for tests and analysis).
        self.stage_steps = 0
        self.advance = self._build_advance()

    def _build_advance(self) -> Callable[..., State]:
        """The step as a closure over plain floats (local names: the cheapest lookups)."""
        (p00, p01, p02, p03), (p10, p11, p12, p13), (p20, p21, p22, p23), (p30, p31, p32, p33) = (
            self.phi
        )
        (g00, g01, g02), (g10, g11, g12), (g20, g21, g22), (g30, g31, g32) = self.gamma
        m_zs, m_vs, m_zu, m_vu, m_fa, m_zr, m_vr = self.bound_weights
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
            if lift_off and (
                w + kt * (zr - zu) + ct * (vr - vu)
                < margin
                + m_zs * abs(zs)
                + m_vs * abs(vs)
                + m_zu * abs(zu)
                + m_vu * abs(vu)
                + m_fa * abs(fa)
                + m_zr * abs(zr)
                + m_vr * abs(vr)
            ):
                owner.stage_steps += 1
                new = stages((zs, vs, zu, vu), h, zr, vr, fa)
            else:
                new = (
                    p00 * zs + p01 * vs + p02 * zu + p03 * vu + g00 * fa + g01 * zr + g02 * vr,
                    p10 * zs + p11 * vs + p12 * zu + p13 * vu + g10 * fa + g11 * zr + g12 * vr,
                    p20 * zs + p21 * vs + p22 * zu + p23 * vu + g20 * fa + g21 * zr + g22 * vr,
                    p30 * zs + p31 * vs + p32 * zu + p33 * vu + g30 * fa + g31 * zr + g32 * vr,
                )
            a, b, c, d = new
            if not isfinite(a + b + c + d):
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
