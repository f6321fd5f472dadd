"""Suspension dampers: linear, asymmetric bilinear (rebound/compression), tabulated force-velocity.

``v = v_s - v_u`` is the deflection rate, m/s: positive in rebound (extension), negative in
compression (bump). :meth:`force_n` returns the damper's force on the body, N (z up), which
opposes the relative motion; the wheel receives the opposite force. A damper at rest exerts no
force, so none of them disturbs the static equilibrium.
"""

from __future__ import annotations

from typing import Protocol, Sequence

from suspension_ros.core.elements.tables import PiecewiseLinear


class Damper(Protocol):
    """A damper element: force on the body from the deflection rate."""

    def force_n(self, deflection_rate_m_s: float) -> float:
        """Force on the body, N."""
        ...

    def small_signal_damping_n_s_per_m(self) -> float:
        """Equivalent linear coefficient at rest, N*s/m (what the linear model uses)."""
        ...


class LinearDamper:
    """``F = -c_s v``.

    Parameters
    ----------
    damping_n_s_per_m : float
        c_s, N*s/m.
    """

    def __init__(self, damping_n_s_per_m: float) -> None:
        self.damping_n_s_per_m = damping_n_s_per_m
        self._neg_c = -damping_n_s_per_m

    def force_n(self, deflection_rate_m_s: float) -> float:
        return self._neg_c * deflection_rate_m_s

    def small_signal_damping_n_s_per_m(self) -> float:
        return self.damping_n_s_per_m


class BilinearDamper:
    """``F = -c_r v`` in rebound (v > 0), ``F = -c_c v`` in compression (v < 0).

    Dampers are usually harder in rebound than in compression (typically 2-4 times), so that a
    bump is absorbed softly and the spring's return is controlled. No knee (second slope above a
    blow-off velocity) here: a digressive or progressive curve is a tabulated damper.

    The equivalent linear coefficient is ``(c_r + c_c) / 2``: for a sinusoidal deflection rate the
    first harmonic of the bilinear force is exactly that coefficient times the rate, at any
    amplitude (describing function), and it is what :func:`linear_state_space` uses.

    Parameters
    ----------
    rebound_n_s_per_m : float
        c_r, N*s/m.
    compression_n_s_per_m : float
        c_c, N*s/m.
    """

    def __init__(self, rebound_n_s_per_m: float, compression_n_s_per_m: float) -> None:
        self.rebound_n_s_per_m = rebound_n_s_per_m
        self.compression_n_s_per_m = compression_n_s_per_m
        self._neg_cr = -rebound_n_s_per_m
        self._neg_cc = -compression_n_s_per_m

    def force_n(self, deflection_rate_m_s: float) -> float:
        if deflection_rate_m_s > 0.0:
            return self._neg_cr * deflection_rate_m_s
        return self._neg_cc * deflection_rate_m_s

    def small_signal_damping_n_s_per_m(self) -> float:
        return 0.5 * (self.rebound_n_s_per_m + self.compression_n_s_per_m)


class TabulatedDamper:
    """``F = -F_tab(v)``, F_tab piecewise linear through a measured force-velocity curve.

    The table gives, at each deflection rate (m/s, rebound positive), the damping force, N, with
    the sign of the rate (a linear damper c is the table ``v -> c v``; rebound forces positive,
    compression forces negative, as on a damper dynamometer plot with rebound up). Linear
    extrapolation with the end slopes beyond the table (see :mod:`.tables`). Seed 003 plots its
    characteristic over ``v_k = Z1' - Z'`` (wheel minus body, compression positive) as the force on
    the body: its curve ``F_K(v_k)`` is this table as ``F_tab(v) = -F_K(-v)``.

    Parameters
    ----------
    velocity_m_s : sequence of float, shape (n,)
        Deflection rates, m/s, strictly increasing, containing 0.0.
    force_n : sequence of float, shape (n,)
        Damping force at each rate, N, non-decreasing, 0.0 at rest.
    """

    def __init__(self, velocity_m_s: Sequence[float], force_n: Sequence[float]) -> None:
        self.curve = PiecewiseLinear(velocity_m_s, force_n)

    def force_n(self, deflection_rate_m_s: float) -> float:
        return -self.curve(deflection_rate_m_s)

    def small_signal_damping_n_s_per_m(self) -> float:
        """Mean of the one-sided slopes at v = 0 (the small-amplitude describing function)."""
        return self.curve.slope_at_zero()
