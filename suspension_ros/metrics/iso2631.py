"""ISO 2631-1:1997 whole-body vibration: Wk, Wd and We weighting, comfort metrics, a_v.

Frequency weighting (ISO 2631-1 Annex A, Table A.1 for the parameters; the same filters as
ISO 8041). With ``s = j 2 pi f`` and ``w_i = 2 pi f_i``, the weighting is the product

    H(s) = H_h(s) H_l(s) H_t(s) H_s(s)

    band limit, high pass  H_h(s) = 1 / (1 + sqrt(2) w1 / s + (w1 / s)^2)
    band limit, low pass   H_l(s) = 1 / (1 + sqrt(2) s / w2 + (s / w2)^2)
    a-v transition         H_t(s) = (1 + s / w3) / (1 + s / (Q4 w4) + (s / w4)^2)
    upward step            H_s(s) = (1 + s / (Q5 w5) + (s / w5)^2) / (1 + s / (Q6 w6) + (s / w6)^2)
                                    * (w5 / w6)^2

The gain constant of the upward step, ``(w5 / w6)^2``, makes ``H_s -> 1`` at high frequency
(and ``(w5/w6)^2 = 0.5`` below f5): this is how the standard writes it, and it is why Wk is about
0.48 at 1 Hz. No other constant is applied (K = 1 for Wk and Wd).

=============  =====  =====  =====  =====  =====  =====  =====  =====
weighting      f1 Hz  f2 Hz  f3 Hz  f4 Hz  Q4     f5 Hz  Q5     f6 Hz / Q6
=============  =====  =====  =====  =====  =====  =====  =====  =====
Wk (z, seat)   0.4    100    12.5   12.5   0.63   2.37   0.91   3.35 / 0.91
Wd (x, y)      0.4    100    2.0    2.0    0.63   -      -      -
We (rx,ry,rz)  0.4    100    1.0    1.0    0.63   -      -      -
=============  =====  =====  =====  =====  =====  =====  =====  =====

We, the rotational weighting (seat surface, comfort), is taken from the same Annex A parameter
table (Table A.1, the name this module gives it): ``f1 = 0.4 Hz``, ``f2 = 100 Hz`` (Q = 1/sqrt 2),
a-v transition ``f3 = f4 = 1 Hz``, ``Q4 = 0.63``, no upward step, K = 1. The project holds no copy
of the standard to check these against; they are taken as stated here (they agree with the We
row of the ISO 8041 parameter table). We weights an *angular* acceleration: rad/s^2 in,
weighted rad/s^2 out.

Vibration total value (ISO 2631-1:1997 clause 8.2.3, comfort, root-sum-of-squares over axes):
``a_v = sqrt(sum_j k_j^2 a_wj^2)``, with the multiplying factors of the seat surface: translations
``k = 1``; rotations ``k = 0.63 m/rad`` about x (roll), ``0.40 m/rad`` about y (pitch),
``0.20 m/rad`` about z (yaw) (:data:`ROTATIONAL_SEAT_FACTORS_M_PER_RAD`, taken as stated in
clause 8.2.3; not checked against a copy of the standard here). With k in m/rad, a rotational
term ``k a_w`` is in m/s^2 like the translational ones. :func:`vibration_total_value` sums the
axes it is given: a model with fewer axes than the six of the standard gives the total over its
own axes only, and says so in its name.

Discretisation: each second-order section is mapped to z by the bilinear transform, pre-warped
at that section's own characteristic frequency (f1, f2, f4, and sqrt(f5 f6) for the step), so
every corner sits at its analog frequency whatever the sample rate. The low-pass band limit
f2 = 100 Hz is 1/5 of the Nyquist frequency at 1 kHz: the bilinear map puts its zeros at Nyquist,
which only deepens the roll-off above the band the standard tabulates. The gain stays within
2 % of ISO 2631-1 Table 3 up to 0.08 fs (the whole 0.5-80 Hz band at 1 kHz, up to 40 Hz at
500 Hz; tested); the error above is the bilinear compression of the 1/f slope, growing as
(pi f / fs)^2. When f2 is at or above 0.45 fs
(sample rates below ~222 Hz) the low pass is left out: the sampling band-limits the signal. A
rate too low for the other corners (below f4 / 0.45) is refused.

The filters run causally (:func:`scipy.signal.sosfilt`, state starting at rest), as a weighting
meter does; the phase is therefore (close to) the analog filter's phase, not zero phase, which
matters for peak-based metrics (crest factor, MTVV, VDV) exactly as it does in a meter. The first
seconds contain the filter's start-up transient (the 0.4 Hz high pass settles in a few seconds).

Metrics of the weighted acceleration a_w(t), m/s^2 (ISO 2631-1 clause 6):

- weighted r.m.s. ``a_w = sqrt(1/T int a_w^2 dt)`` (clause 6.1; sampled: mean of squares);
- crest factor ``max |a_w(t)| / a_w`` (6.2.1; the basic method is valid up to 9);
- MTVV, the maximum of the running r.m.s. with *linear* integration over tau = 1 s
  ``a_w(t0) = sqrt(1/tau int_{t0-tau}^{t0} a_w^2 dt)`` (clause 6.3.1; only windows that lie wholly
  inside the record count, so a record shorter than tau has no MTVV: NaN);
- VDV ``(int a_w^4 dt)^(1/4)``, m/s^1.75 (clause 6.3.2; sampled: rectangle rule ``sum a_w^4 dt``).

Comfort (Annex C, C.2.3): the bands overlap, and we report every label whose band contains a_w
(lower bound inclusive, upper bound exclusive), from the mildest to the harshest.

When the basic method is not enough (ISO 2631-1:1997 6.2.1: it holds for crest factors up to 9;
6.3.3: the additional methods matter when MTVV / a_w exceeds 1.5 or VDV / (a_w T^(1/4)) exceeds
1.75), :attr:`ComfortMetrics.basic_method_exceeded` names the criteria tripped and
:func:`comfort_category_text` writes them beside the comfort label: a_w alone then underrates the
shocks, and MTVV and VDV are the figures to read.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import signal

from suspension_ros.metrics.validation import check_dt, signal_1d

__all__ = [
    'BASIC_METHOD_RULE',
    'COMFORT_BANDS',
    'CREST_FACTOR_LIMIT',
    'MTVV_RATIO_LIMIT',
    'ROTATIONAL_SEAT_FACTORS_M_PER_RAD',
    'WD',
    'WE',
    'WEIGHTINGS',
    'WK',
    'ComfortMetrics',
    'RunningComfortMeter',
    'VDV_RATIO_LIMIT',
    'Weighting',
    'WeightingFilter',
    'analog_weighting_response',
    'comfort_category_text',
    'comfort_labels',
    'comfort_metrics',
    'crest_factor',
    'mtvv_m_s2',
    'vdv_m_s175',
    'vibration_total_value',
    'weight_acceleration',
    'weighted_rms_m_s2',
    'weighting_sos',
]


@dataclass(frozen=True)
class Weighting:
    """Parameters of one ISO 2631-1 weighting (Annex A, Table A.1); frequencies in Hz.

    ``f5_hz = None`` means no upward step (Wd, We).
    """

    name: str
    f1_hz: float
    f2_hz: float
    f3_hz: float
    f4_hz: float
    q4: float
    f5_hz: float | None = None
    q5: float | None = None
    f6_hz: float | None = None
    q6: float | None = None


#: Vertical (z) weighting for seated, standing and recumbent persons (ISO 2631-1 Table A.1).
WK = Weighting('wk', 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
#: Horizontal (x, y) weighting (ISO 2631-1 Table A.1).
WD = Weighting('wd', 0.4, 100.0, 2.0, 2.0, 0.63)
#: Rotational (rx, ry, rz) weighting of the seat surface, on angular acceleration (rad/s^2);
#: ISO 2631-1 Annex A parameter table (values as taken in the module docstring).
WE = Weighting('we', 0.4, 100.0, 1.0, 1.0, 0.63)
WEIGHTINGS: dict[str, Weighting] = {'wk': WK, 'wd': WD, 'we': WE}

#: Multiplying factors k of rotational vibration on the seat surface, comfort, m/rad, by axis of
#: rotation: x (roll), y (pitch), z (yaw) (ISO 2631-1:1997 clause 8.2.3, as taken in the module
#: docstring). Translations on the seat surface have k = 1.
ROTATIONAL_SEAT_FACTORS_M_PER_RAD: dict[str, float] = {'x': 0.63, 'y': 0.40, 'z': 0.20}

_Q_BUTTERWORTH = 1.0 / math.sqrt(2.0)


def _weighting(weighting: str | Weighting) -> Weighting:
    if isinstance(weighting, Weighting):
        return weighting
    try:
        return WEIGHTINGS[weighting.lower()]
    except KeyError:
        raise ValueError(f'weighting {weighting!r}: allowed are {sorted(WEIGHTINGS)}') from None


def _analog_sections(w: Weighting) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """The cascade as second-order analog sections ``(b, a, f_prewarp_hz)``, highest power first.

    Every polynomial is written in ``s`` with its coefficients in SI (rad/s).
    """
    w1, w2, w3, w4 = (2.0 * math.pi * f for f in (w.f1_hz, w.f2_hz, w.f3_hz, w.f4_hz))
    q = _Q_BUTTERWORTH
    sections = [
        # H_h = s^2 / (s^2 + w1/Q s + w1^2)
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / q, w1 * w1]), w.f1_hz),
        # H_l = w2^2 / (s^2 + w2/Q s + w2^2)
        (np.array([0.0, 0.0, w2 * w2]), np.array([1.0, w2 / q, w2 * w2]), w.f2_hz),
        # H_t = (w4^2 / w3) (s + w3) / (s^2 + w4/Q4 s + w4^2)
        (np.array([0.0, w4 * w4 / w3, w4 * w4]), np.array([1.0, w4 / w.q4, w4 * w4]), w.f4_hz),
    ]
    if w.f5_hz is not None:
        assert w.q5 is not None and w.f6_hz is not None and w.q6 is not None
        w5, w6 = 2.0 * math.pi * w.f5_hz, 2.0 * math.pi * w.f6_hz
        # H_s = (w5/w6)^2 (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2)
        #     = (s^2 + w5/Q5 s + w5^2) / (s^2 + w6/Q6 s + w6^2): the gain constant cancels exactly.
        # One biquad (splitting it would put a double pole at s = 0), pre-warped at sqrt(f5 f6).
        sections.append(
            (
                np.array([1.0, w5 / w.q5, w5 * w5]),
                np.array([1.0, w6 / w.q6, w6 * w6]),
                math.sqrt(w.f5_hz * w.f6_hz),
            )
        )
    return sections


def analog_weighting_response(weighting: str | Weighting, frequency_hz: np.ndarray) -> np.ndarray:
    """Complex response of the analog weighting H(j 2 pi f), written as in Annex A.

    Parameters
    ----------
    weighting : {'wk', 'wd', 'we'} or Weighting
    frequency_hz : array of shape (M,), Hz (> 0)

    Returns
    -------
    ndarray of complex, shape (M,), dimensionless (acceleration in, weighted acceleration out;
    angular acceleration for We).
    """
    w = _weighting(weighting)
    s = 2j * math.pi * np.asarray(frequency_hz, dtype=float)
    w1, w2, w3, w4 = (2.0 * math.pi * f for f in (w.f1_hz, w.f2_hz, w.f3_hz, w.f4_hz))
    q = _Q_BUTTERWORTH
    h_h = 1.0 / (1.0 + w1 / (q * s) + (w1 / s) ** 2)
    h_l = 1.0 / (1.0 + s / (q * w2) + (s / w2) ** 2)
    h_t = (1.0 + s / w3) / (1.0 + s / (w.q4 * w4) + (s / w4) ** 2)
    h = h_h * h_l * h_t
    if w.f5_hz is not None:
        assert w.q5 is not None and w.f6_hz is not None and w.q6 is not None
        w5, w6 = 2.0 * math.pi * w.f5_hz, 2.0 * math.pi * w.f6_hz
        h_s = (
            (1.0 + s / (w.q5 * w5) + (s / w5) ** 2)
            / (1.0 + s / (w.q6 * w6) + (s / w6) ** 2)
            * (w5 / w6) ** 2
        )
        h = h * h_s
    return h


def _bilinear_prewarped(b: np.ndarray, a: np.ndarray, f_hz: float, fs_hz: float) -> np.ndarray:
    """One analog second-order section to a digital sos row, bilinear, pre-warped at ``f_hz``.

    With ``w0 = 2 pi f_hz`` the substitution is ``s = k (z - 1) / (z + 1)``,
    ``k = w0 / tan(w0 / (2 fs))``, which maps the analog w0 exactly onto the digital w0.
    """
    w0 = 2.0 * math.pi * f_hz
    k = w0 / math.tan(w0 / (2.0 * fs_hz))
    # scipy.signal.bilinear uses s = 2 fs (z - 1)/(z + 1); pass fs' = k / 2 for the pre-warped map.
    bz, az = signal.bilinear(b, a, fs=k / 2.0)
    bz = np.concatenate([np.zeros(3 - len(bz)), bz])
    az = np.concatenate([np.zeros(3 - len(az)), az])
    return np.concatenate([bz / az[0], az / az[0]])


def weighting_sos(weighting: str | Weighting, fs_hz: float) -> np.ndarray:
    """Second-order sections of the digital weighting filter at sample rate ``fs_hz``.

    Parameters
    ----------
    weighting : {'wk', 'wd', 'we'} or Weighting
    fs_hz : float
        Sample rate, Hz. The low-pass band limit f2 is dropped when it is at or above 0.45 fs
        (the sampling then band-limits the signal); every other corner must lie below 0.45 fs.

    Returns
    -------
    ndarray of shape (n_sections, 6), for :func:`scipy.signal.sosfilt`.
    """
    w = _weighting(weighting)
    if not (fs_hz > 0.0 and math.isfinite(fs_hz)):
        raise ValueError(f'sample rate fs_hz = {fs_hz!r} Hz: must be a positive finite number')
    rows = []
    for index, (b, a, f_hz) in enumerate(_analog_sections(w)):
        if f_hz >= 0.45 * fs_hz:
            if index == 1:
                continue  # the band-limiting low pass: the sampling itself limits the band
            raise ValueError(
                f'weighting {w.name}: corner {f_hz} Hz does not fit below 0.45 * fs = '
                f'{0.45 * fs_hz} Hz; '
                f'sample rate fs_hz = {fs_hz} Hz too low (need > {f_hz / 0.45:.1f} Hz)'
            )
        rows.append(_bilinear_prewarped(b, a, f_hz, fs_hz))
    return np.array(rows)


class WeightingFilter:
    """Causal ISO 2631-1 weighting filter that can be fed chunk by chunk.

    The sosfilt state is carried between calls, so filtering a signal in chunks gives the same
    output as filtering it whole (to round-off). The state starts at rest (zeros), as a meter does.

    Parameters
    ----------
    weighting : {'wk', 'wd', 'we'} or Weighting
    fs_hz : float
        Sample rate, Hz.
    """

    def __init__(self, weighting: str | Weighting, fs_hz: float) -> None:
        self.weighting = _weighting(weighting)
        self.fs_hz = float(fs_hz)
        self.sos = weighting_sos(self.weighting, self.fs_hz)
        self._zi = np.zeros((self.sos.shape[0], 2))

    def process(self, acceleration_m_s2: np.ndarray) -> np.ndarray:
        """Weight the next chunk, shape (n,) m/s^2 -> weighted acceleration, shape (n,) m/s^2."""
        x = np.asarray(acceleration_m_s2, dtype=float)
        y, self._zi = signal.sosfilt(self.sos, x, zi=self._zi)
        return y

    def reset(self) -> None:
        """Back to rest."""
        self._zi[:] = 0.0


def weight_acceleration(
    acceleration_m_s2: np.ndarray, fs_hz: float, weighting: str | Weighting = 'wk'
) -> np.ndarray:
    """Frequency-weighted acceleration a_w(t), m/s^2, shape (N,): causal, filter starts at rest."""
    return WeightingFilter(weighting, fs_hz).process(acceleration_m_s2)


def weighted_rms_m_s2(weighted_m_s2: np.ndarray) -> float:
    """Weighted r.m.s. a_w, m/s^2 (ISO 2631-1 clause 6.1, sampled), of a weighted signal (N,)."""
    x = signal_1d(weighted_m_s2, 'weighted r.m.s.')
    return float(np.sqrt(np.mean(x * x)))


def crest_factor(weighted_m_s2: np.ndarray) -> float:
    """Crest factor ``max |a_w(t)| / a_w`` (ISO 2631-1 6.2.1), -; NaN for a zero signal."""
    x = signal_1d(weighted_m_s2, 'crest factor')
    a_w = weighted_rms_m_s2(x)
    return float(np.max(np.abs(x)) / a_w) if a_w > 0.0 else float('nan')


def mtvv_m_s2(weighted_m_s2: np.ndarray, dt_s: float, integration_time_s: float = 1.0) -> float:
    """Maximum transient vibration value, m/s^2: max of the linear running r.m.s. (clause 6.3.1).

    The window holds ``round(integration_time_s / dt_s)`` samples; only full windows count, so
    a record shorter than the window gives NaN.
    """
    meter = _RunningRms(_window_samples(dt_s, integration_time_s))
    meter.add(signal_1d(weighted_m_s2, 'MTVV'))
    return meter.max_rms


def vdv_m_s175(weighted_m_s2: np.ndarray, dt_s: float) -> float:
    """Vibration dose value ``(int a_w^4 dt)^(1/4)``, m/s^1.75 (clause 6.3.2; rectangle rule)."""
    x = signal_1d(weighted_m_s2, 'VDV')
    check_dt(dt_s)
    return float((np.sum(x**4) * dt_s) ** 0.25)


def _window_samples(dt_s: float, integration_time_s: float) -> int:
    check_dt(dt_s)
    if not (integration_time_s > 0.0):
        raise ValueError(
            f'integration_time_s = {integration_time_s!r} s: must be > 0 (ISO 2631-1: 1.0 s)'
        )
    return max(1, int(round(integration_time_s / dt_s)))


#: Annex C comfort scale: (label, lower bound m/s^2 inclusive, upper bound m/s^2 exclusive).
COMFORT_BANDS: tuple[tuple[str, float, float], ...] = (
    ('not uncomfortable', 0.0, 0.315),
    ('a little uncomfortable', 0.315, 0.63),
    ('fairly uncomfortable', 0.5, 1.0),
    ('uncomfortable', 0.8, 1.6),
    ('very uncomfortable', 1.25, 2.5),
    ('extremely uncomfortable', 2.0, math.inf),
)


def vibration_total_value(components: Sequence[tuple[float, float]]) -> float:
    """Vibration total value ``a_v = sqrt(sum_j (k_j a_wj)^2)`` (ISO 2631-1 clause 8.2.3), m/s^2.

    Parameters
    ----------
    components : sequence of (k, a_w)
        Per axis: the multiplying factor k (1 for a translation, dimensionless; m/rad for a
        rotation, :data:`ROTATIONAL_SEAT_FACTORS_M_PER_RAD`) and the weighted r.m.s. a_w of that
        axis (m/s^2, or rad/s^2 for a rotation). The sum is over the axes given: leave out an
        axis the model does not have, and name the result for the axes it holds.

    Returns
    -------
    float
        a_v, m/s^2; NaN if any term is NaN.

    Raises
    ------
    ValueError
        No axis given, or a negative factor or a_w.
    """
    if not components:
        raise ValueError('vibration total value: no axis given')
    total = 0.0
    for index, (k, a_w) in enumerate(components):
        if k < 0.0 or a_w < 0.0:
            raise ValueError(
                f'vibration total value: axis {index}: k = {k!r} and a_w = {a_w!r} must be >= 0'
            )
        total += (k * a_w) ** 2
    return math.sqrt(total)


def comfort_labels(a_w_m_s2: float) -> tuple[str, ...]:
    """Every Annex C label whose band contains a_w (bands overlap), mildest first.

    Bounds: lower inclusive, upper exclusive; so 0.315 is 'a little uncomfortable' only and 2.0
    is 'very' and 'extremely uncomfortable'. NaN or negative values raise.
    """
    if not (a_w_m_s2 >= 0.0):
        raise ValueError(f'weighted r.m.s. a_w = {a_w_m_s2!r} m/s^2: must be >= 0')
    return tuple(label for label, lo, hi in COMFORT_BANDS if lo <= a_w_m_s2 < hi)


class _RunningRms:
    """Maximum of a linear (boxcar) running r.m.s. over ``n`` samples, fed chunk by chunk.

    Keeps only the last n - 1 squares between chunks: memory bounded by the window.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self._tail = np.zeros(0)
        self._max_mean_square = -1.0

    def add(self, x: np.ndarray) -> None:
        sq = np.concatenate([self._tail, x * x])
        if sq.size >= self.n:
            c = np.concatenate([[0.0], np.cumsum(sq)])
            window_sums = c[self.n :] - c[: -self.n]
            # cumsum differences can come out a hair below 0 for a zero signal
            self._max_mean_square = max(
                self._max_mean_square, float(np.max(window_sums)) / self.n, 0.0
            )
        self._tail = sq[-(self.n - 1) :] if self.n > 1 else np.zeros(0)

    @property
    def max_rms(self) -> float:
        return math.sqrt(self._max_mean_square) if self._max_mean_square >= 0.0 else float('nan')


#: ISO 2631-1:1997 6.2.1: the basic method (a_w) is normally sufficient up to this crest factor.
CREST_FACTOR_LIMIT = 9.0
#: ISO 2631-1:1997 6.3.3: above this MTVV / a_w the additional methods matter ...
MTVV_RATIO_LIMIT = 1.5
#: ... and above this VDV / (a_w T^(1/4)).
VDV_RATIO_LIMIT = 1.75

#: One line on what "basic method insufficient" beside a comfort label means.
BASIC_METHOD_RULE = (
    'basic method insufficient: ISO 2631-1:1997 6.2.1 (crest factor > '
    f'{CREST_FACTOR_LIMIT:g}) or 6.3.3 (MTVV ratio = MTVV / a_w > {MTVV_RATIO_LIMIT:g}, VDV ratio '
    f'= VDV / (a_w T^1/4) > {VDV_RATIO_LIMIT:g}): a_w alone underrates the shocks; read MTVV and '
    'VDV'
)


def comfort_category_text(labels: Sequence[str], exceeded: Sequence[str] = ()) -> str:
    """The comfort category as printed: Annex C labels joined by ' / ', criteria tripped beside.

    ``'fairly uncomfortable (basic method insufficient: MTVV ratio > 1.5)'`` when ``exceeded``
    (:attr:`ComfortMetrics.basic_method_exceeded`) names any criterion, else the labels alone.
    """
    text = ' / '.join(labels)
    if exceeded:
        text += f' (basic method insufficient: {", ".join(exceeded)})'
    return text


@dataclass(frozen=True)
class ComfortMetrics:
    """ISO 2631-1 metrics of one weighted acceleration record (units in the names)."""

    weighting: str
    duration_s: float
    a_w_m_s2: float
    peak_m_s2: float
    crest_factor: float
    mtvv_m_s2: float
    vdv_m_s175: float
    comfort: tuple[str, ...]

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w; above 1.5 the basic method may underestimate (ISO 2631-1 clause 6.3.3)."""
        return self.mtvv_m_s2 / self.a_w_m_s2 if self.a_w_m_s2 > 0.0 else float('nan')

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w T^(1/4)); above 1.75 the basic method may underestimate (clause 6.3.3)."""
        denom = self.a_w_m_s2 * self.duration_s**0.25
        return self.vdv_m_s175 / denom if denom > 0.0 else float('nan')

    @property
    def basic_method_exceeded(self) -> tuple[str, ...]:
        """The criteria of ISO 2631-1 6.2.1 and 6.3.3 this record trips, in that order.

        A subset of ``('crest factor > 9', 'MTVV ratio > 1.5', 'VDV ratio > 1.75')``; a NaN
        figure (a zero signal, a record shorter than the MTVV window) trips nothing.
        """
        checks = (
            (self.crest_factor, CREST_FACTOR_LIMIT, 'crest factor'),
            (self.mtvv_ratio, MTVV_RATIO_LIMIT, 'MTVV ratio'),
            (self.vdv_ratio, VDV_RATIO_LIMIT, 'VDV ratio'),
        )
        return tuple(f'{name} > {limit:g}' for value, limit, name in checks if value > limit)


class RunningComfortMeter:
    """Weighting filter plus running accumulators: a_w, peak, MTVV and VDV in bounded memory.

    Feed raw (unweighted, gravity-free) acceleration chunk by chunk with :meth:`add`; the result
    equals :func:`comfort_metrics` of the whole signal (to round-off).

    Parameters
    ----------
    fs_hz : float
        Sample rate, Hz.
    weighting : {'wk', 'wd', 'we'} or Weighting
    integration_time_s : float
        MTVV running r.m.s. window, s (ISO 2631-1: 1 s, linear integration).
    """

    def __init__(
        self, fs_hz: float, weighting: str | Weighting = 'wk', integration_time_s: float = 1.0
    ) -> None:
        self._filter = WeightingFilter(weighting, fs_hz)
        self.dt_s = 1.0 / float(fs_hz)
        self._running = _RunningRms(_window_samples(self.dt_s, integration_time_s))
        self._n = 0
        self._sum_sq = 0.0
        self._sum_4 = 0.0
        self._peak = 0.0

    def add(self, acceleration_m_s2: np.ndarray) -> np.ndarray:
        """Weight and accumulate the next chunk (n,) m/s^2; returns its weighted values (n,)."""
        y = self._filter.process(np.asarray(acceleration_m_s2, dtype=float))
        if y.size:
            y2 = y * y
            self._n += y.size
            self._sum_sq += float(np.sum(y2))
            self._sum_4 += float(np.sum(y2 * y2))
            self._peak = max(self._peak, float(np.max(np.abs(y))))
            self._running.add(y)
        return y

    def result(self) -> ComfortMetrics:
        """The metrics of everything added so far."""
        if self._n == 0:
            raise ValueError('comfort metrics: no samples added')
        a_w = math.sqrt(self._sum_sq / self._n)
        return ComfortMetrics(
            weighting=self._filter.weighting.name,
            duration_s=self._n * self.dt_s,
            a_w_m_s2=a_w,
            peak_m_s2=self._peak,
            crest_factor=self._peak / a_w if a_w > 0.0 else float('nan'),
            mtvv_m_s2=self._running.max_rms,
            vdv_m_s175=(self._sum_4 * self.dt_s) ** 0.25,
            comfort=comfort_labels(a_w),
        )


def comfort_values(iso: ComfortMetrics, prefix: str) -> dict[str, float]:
    """The numbers of ``iso`` as metric entries, each key ``prefix`` + its name.

    ``rms_m_s2`` (a_w), ``peak_m_s2``, ``crest_factor``, ``mtvv_m_s2``, ``vdv_m_s175`` and the
    two ratios of the 6.3.3 criteria, ``mtvv_ratio`` and ``vdv_ratio``.
    """
    return {
        prefix + 'rms_m_s2': iso.a_w_m_s2,
        prefix + 'peak_m_s2': iso.peak_m_s2,
        prefix + 'crest_factor': iso.crest_factor,
        prefix + 'mtvv_m_s2': iso.mtvv_m_s2,
        prefix + 'vdv_m_s175': iso.vdv_m_s175,
        prefix + 'mtvv_ratio': iso.mtvv_ratio,
        prefix + 'vdv_ratio': iso.vdv_ratio,
    }


def comfort_metrics(
    acceleration_m_s2: np.ndarray,
    fs_hz: float,
    weighting: str | Weighting = 'wk',
    integration_time_s: float = 1.0,
) -> ComfortMetrics:
    """The ISO 2631-1 metrics of a raw acceleration record (N,) m/s^2 sampled at ``fs_hz``."""
    meter = RunningComfortMeter(fs_hz, weighting, integration_time_s)
    meter.add(signal_1d(acceleration_m_s2, 'comfort metrics'))
    return meter.result()
