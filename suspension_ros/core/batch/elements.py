"""The suspension elements vectorised over variants: springs, dampers, bump stops, friction.

Each class takes the scalar elements of N variants (:func:`~suspension_ros.core.plant.factory.
make_elements`, one per variant, all of the same kind) and evaluates their forces on arrays of
shape (N,): the deflection ``d = z_s - z_u`` (m) and its rate ``v`` (m/s), one value per
variant. The expressions are the scalar elements' (:mod:`suspension_ros.core.elements`), in
their order, with branches as masks; each variant's parameters are its own.

A gas spring compressed to zero volume raises :class:`~suspension_ros.core.elements.springs.
GasSpringError` in the scalar plant; here it marks the variant in ``failed`` (and evaluates it
at the static volume, so that the others go on): the batch then runs that variant one by one,
which raises the error for it.
"""

from __future__ import annotations

from typing import Sequence, cast

import numpy as np

from suspension_ros.core.elements.bump_stops import BumpStops
from suspension_ros.core.elements.dampers import (
    BilinearDamper,
    Damper,
    LinearDamper,
    TabulatedDamper,
)
from suspension_ros.core.elements.friction import CoulombFriction
from suspension_ros.core.elements.springs import GasSpring, LinearSpring, Spring, TabulatedSpring
from suspension_ros.core.elements.tables import PiecewiseLinear
from suspension_ros.core.plant.factory import SuspensionElements


def _column(values: Sequence[float]) -> np.ndarray:
    return np.array(values, dtype=np.float64)


class BatchPiecewiseLinear:
    """N piecewise-linear curves, each extrapolated with its end slopes (``PiecewiseLinear``).

    One table shared by every variant is read with one ``searchsorted``; tables that differ
    (values or length) are padded to the longest, the missing breakpoints at +inf so that they
    never count, and read per variant.
    """

    def __init__(self, curves: Sequence[PiecewiseLinear]) -> None:
        first = curves[0]
        self.shared = all(c.x == first.x and c.y == first.y for c in curves)
        if self.shared:
            self._x = _column(first.x)
            self._y = _column(first.y)
            self._s = _column(first.slopes)
            self._inner = self._x[1:-1]
            return
        m = max(len(c.x) for c in curves)
        n = len(curves)
        self._x2 = np.zeros((n, m))
        self._y2 = np.zeros((n, m))
        self._s2 = np.zeros((n, m - 1))
        self._inner2 = np.full((n, m - 2), np.inf)
        for i, c in enumerate(curves):
            k = len(c.x)
            self._x2[i, :k] = c.x
            self._y2[i, :k] = c.y
            self._s2[i, : k - 1] = c.slopes
            self._inner2[i, : k - 2] = c.x[1:-1]
        self._rows = np.arange(n)

    def __call__(self, q: np.ndarray) -> np.ndarray:
        """The curves at ``q``, shape (N,): variant i's curve at ``q[i]``."""
        if self.shared:
            i = np.searchsorted(self._inner, q, side='right')
            return self._y[i] + self._s[i] * (q - self._x[i])
        # bisect_right over the inner breakpoints: how many of them are <= q.
        i = np.count_nonzero(self._inner2 <= q[:, None], axis=1)
        rows = self._rows
        return self._y2[rows, i] + self._s2[rows, i] * (q - self._x2[rows, i])


class BatchSpring:
    """The springs of N variants, all linear, all tabulated or all gas (shape (N,) forces)."""

    def __init__(self, springs: Sequence[Spring]) -> None:
        kind = type(springs[0])
        self.failed = np.zeros(len(springs), dtype=bool)
        if kind is LinearSpring:
            linear = cast(Sequence[LinearSpring], springs)
            self._neg_k = -_column([s.stiffness_n_per_m for s in linear])
            self.force_n = self._linear
        elif kind is TabulatedSpring:
            tabulated = cast(Sequence[TabulatedSpring], springs)
            self._curve = BatchPiecewiseLinear([s.curve for s in tabulated])
            self.force_n = self._tabulated
        elif kind is GasSpring:
            gas = cast(Sequence[GasSpring], springs)
            self._area = _column([s.area_m2 for s in gas])
            self._volume = _column([s.volume_m3 for s in gas])
            self._index = _column([s.polytropic_index for s in gas])
            self._p0a = _column([s.static_pressure_pa * s.area_m2 for s in gas])
            self.force_n = self._gas
        else:
            raise TypeError(f'BatchSpring: no vectorised form of {kind.__name__}')

    def _linear(self, d: np.ndarray) -> np.ndarray:
        return self._neg_k * d

    def _tabulated(self, d: np.ndarray) -> np.ndarray:
        return -self._curve(d)

    def _gas(self, d: np.ndarray) -> np.ndarray:
        v = self._volume + self._area * d
        bad = ~(v > 0.0)
        if bad.any():
            self.failed |= bad
            v = np.where(bad, self._volume, v)
        return self._p0a * ((self._volume / v) ** self._index - 1.0)


class BatchDamper:
    """The dampers of N variants, all linear, all bilinear or all tabulated."""

    def __init__(self, dampers: Sequence[Damper]) -> None:
        kind = type(dampers[0])
        if kind is LinearDamper:
            linear = cast(Sequence[LinearDamper], dampers)
            self._neg_c = -_column([d.damping_n_s_per_m for d in linear])
            self.force_n = self._linear
        elif kind is BilinearDamper:
            bilinear = cast(Sequence[BilinearDamper], dampers)
            self._neg_cr = -_column([d.rebound_n_s_per_m for d in bilinear])
            self._neg_cc = -_column([d.compression_n_s_per_m for d in bilinear])
            self.force_n = self._bilinear
        elif kind is TabulatedDamper:
            tabulated = cast(Sequence[TabulatedDamper], dampers)
            self._curve = BatchPiecewiseLinear([d.curve for d in tabulated])
            self.force_n = self._tabulated
        else:
            raise TypeError(f'BatchDamper: no vectorised form of {kind.__name__}')

    def _linear(self, v: np.ndarray) -> np.ndarray:
        return self._neg_c * v

    def _bilinear(self, v: np.ndarray) -> np.ndarray:
        return np.where(v > 0.0, self._neg_cr, self._neg_cc) * v

    def _tabulated(self, v: np.ndarray) -> np.ndarray:
        return -self._curve(v)


class BatchBumpStops:
    """The bump stops of N variants (``BumpStops.force_n`` per variant)."""

    def __init__(self, stops: Sequence[BumpStops]) -> None:
        self._cc = _column([s.compression_clearance_m for s in stops])
        self._cr = _column([s.rebound_clearance_m for s in stops])
        self._k1 = _column([s.stiffness_n_per_m for s in stops])
        self._k3 = _column([s.cubic_stiffness_n_per_m3 for s in stops])
        self._c = _column([s.damping_n_s_per_m for s in stops])
        self._depth = _column([s.damping_depth_m for s in stops])
        self._c_per_depth = self._c / self._depth

    def _stop(self, x: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """``BumpStops.stop_force_n``: the force of one stop at penetration x (0 for x <= 0)."""
        c = np.where(x >= self._depth, self._c, self._c_per_depth * x)
        f = x * (self._k1 + self._k3 * x * x) + c * rate
        return np.where((x > 0.0) & (f > 0.0), f, 0.0)

    def force_n(self, d: np.ndarray, v: np.ndarray) -> np.ndarray:
        xc = -d - self._cc
        xr = d - self._cr
        compression = xc > 0.0
        return np.where(
            compression,
            self._stop(xc, -v),
            np.where(xr > 0.0, -self._stop(xr, v), 0.0),
        )


class BatchFriction:
    """The smoothed Coulomb friction of N variants, ``-F_c tanh(v / v_eps)``."""

    def __init__(self, friction: Sequence[CoulombFriction]) -> None:
        self._neg_fc = -_column([f.friction_n for f in friction])
        self._inv_v = 1.0 / _column([f.velocity_scale_m_s for f in friction])

    def force_n(self, d: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self._neg_fc * np.tanh(v * self._inv_v)


def element_kind(e: SuspensionElements) -> tuple[str, str, bool, bool]:
    """What must agree for variants to share a :class:`BatchElements`: the element classes.

    (spring class, damper class, bump stops on, friction on).
    """
    return (
        type(e.spring).__name__,
        type(e.damper).__name__,
        e.bump_stops is not None,
        e.friction is not None,
    )


class BatchElements:
    """The elements of N variants of one :func:`element_kind`.

    The force law of the element plant.

    ``suspension_force_n(d, v, fa)`` is the scalar plant's ``_forces_elements`` sum: spring,
    damper and actuator force, then the bump stops, then the friction (that order, as the scalar
    adds them).
    """

    def __init__(self, elements: Sequence[SuspensionElements]) -> None:
        kinds = {element_kind(e) for e in elements}
        if len(kinds) != 1:
            raise ValueError(f'BatchElements: the variants differ in their elements: {kinds}')
        self.spring = BatchSpring([e.spring for e in elements])
        self.damper = BatchDamper([e.damper for e in elements])
        first = elements[0]
        self.extras: list[BatchBumpStops | BatchFriction] = []
        if first.bump_stops is not None:
            self.extras.append(BatchBumpStops([cast(BumpStops, e.bump_stops) for e in elements]))
        if first.friction is not None:
            self.extras.append(
                BatchFriction([cast(CoulombFriction, e.friction) for e in elements])
            )

    @property
    def failed(self) -> np.ndarray:
        """Variants whose gas spring reached zero volume, bool (N,)."""
        return self.spring.failed

    def suspension_force_n(self, d: np.ndarray, v: np.ndarray, fa: np.ndarray) -> np.ndarray:
        """Force on the body of the elements plus the actuator, N, shape (N,)."""
        f = self.spring.force_n(d) + self.damper.force_n(v) + fa
        for extra in self.extras:
            f = f + extra.force_n(d, v)
        return f
