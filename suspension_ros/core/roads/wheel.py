"""The road under one wheel of a vehicle: the profile read in distance, at the vehicle's speed.

Every profile (:mod:`~suspension_ros.core.roads.factory`) is a function of time p(tau) at the
scenario's ``vehicle_speed_m_s``, the reference speed v_ref: the feature that starts at
``start_time_s`` lies ``v_ref * start_time_s`` metres down the road, a profile stated in time
(step, sine, noise) is read as the road laid out at v_ref. A wheel at distance x (m) from the
start of the run is therefore on the profile at ``tau = x / v_ref`` and sees

    height  z = p(tau)
    rate    dz/dt = p'(tau) v(t) / v_ref

with v(t) the vehicle speed and ``x = x_front(t) - behind``, ``x_front`` the distance the front
axle has travelled (the speed law's) and ``behind`` the wheelbase L for a rear wheel (0 for a
front wheel). Before the wheel reaches x = 0 (a rear wheel in the first L metres) tau is negative
and every profile is flat there.

Constant speed (``speed_source: parameter``, v = v_ref) is computed without the division and the
product, so that nothing rounds differently from the profile itself:

- front wheel: ``tau = t``, the profile's own sample, bit for bit (the quarter car's road);
- rear wheel: ``tau = t - L / v_ref``, the front wheel's road ``L / v_ref`` later.

Under a varying speed the rear wheel meets a feature after travelling the same distance as the
front wheel, not a fixed time later.
"""

from __future__ import annotations

import numpy as np

from suspension_ros.core.errors import ParameterError
from suspension_ros.core.roads.factory import make_road
from suspension_ros.core.roads.params import TOPIC_SPEED_SOURCES, RoadParams, RoadWheelParams
from suspension_ros.core.roads.sample import RoadProfile, RoadSample
from suspension_ros.core.roads.speed import MeasuredSpeed, SpeedLaw, SpeedProfile


class WheelRoad:
    """The road under one wheel (module docstring); ``sample(t)`` as every road profile.

    Parameters
    ----------
    profile : RoadProfile
        The profile in time at the reference speed.
    reference_speed_m_s : float
        v_ref, m/s (> 0): the speed the profile is stated at.
    behind_m : float
        How far the wheel is behind the front axle, m (>= 0; L for a rear wheel).
    speed : SpeedLaw or None
        The vehicle's speed law (distance of the front axle from t = 0); None: the constant
        reference speed, computed exactly (module docstring).
    """

    def __init__(
        self,
        profile: RoadProfile,
        reference_speed_m_s: float,
        behind_m: float = 0.0,
        speed: SpeedLaw | None = None,
    ) -> None:
        if not reference_speed_m_s > 0.0:
            raise ValueError(
                f'WheelRoad: reference_speed_m_s = {reference_speed_m_s!r} m/s: must be > 0'
            )
        if not behind_m >= 0.0:
            raise ValueError(f'WheelRoad: behind_m = {behind_m!r} m: must be >= 0')
        self.profile = profile
        self.reference_speed_m_s = float(reference_speed_m_s)
        self.behind_m = float(behind_m)
        self.speed = speed
        #: Constant speed: the time the wheel is behind the front axle, L / v_ref, s.
        self.delay_s = self.behind_m / self.reference_speed_m_s

    def sample(self, time_s: float) -> RoadSample:
        """Height (m) and rate (m/s) under the wheel at time ``time_s`` (s)."""
        if self.speed is None:
            if self.behind_m == 0.0:
                return self.profile.sample(time_s)
            return self.profile.sample(time_s - self.delay_s)
        x = self.speed.distance_m(time_s) - self.behind_m
        s = self.profile.sample(x / self.reference_speed_m_s)
        return RoadSample(
            s.height_m, s.rate_m_s * self.speed.speed_m_s(time_s) / self.reference_speed_m_s
        )

    def sample_times(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """:meth:`sample` at every time at once, or None where it cannot be bit for bit.

        At constant speed, when the profile has ``sample_times``
        (:class:`~suspension_ros.core.roads.sample.RunSampled`): the front wheel's is the
        profile's, the rear wheel's the profile's at ``t - L / v_ref`` (the same subtraction,
        elementwise). Under a speed law, or for a profile without it, None: sample per step.
        """
        sample_times = getattr(self.profile, 'sample_times', None)
        if self.speed is not None or sample_times is None:
            return None
        if self.behind_m == 0.0:
            return sample_times(times_s)
        return sample_times(times_s - self.delay_s)

    def ready(self, time_s: float) -> bool:
        """Whether the speed at ``time_s`` is known (always, unless it is measured).

        A measured speed (:class:`~suspension_ros.core.roads.speed.MeasuredSpeed`) is known up
        to its newest sample: a lock-step road generator waits until this is True before it
        answers step ``time_s``; in real time it answers at once with the held speed.
        """
        if isinstance(self.speed, MeasuredSpeed):
            return self.speed.known_up_to(time_s)
        return True

    def __repr__(self) -> str:
        speed = 'constant' if self.speed is None else repr(self.speed)
        return (
            f'WheelRoad({self.profile!r}, v_ref={self.reference_speed_m_s} m/s, '
            f'behind={self.behind_m} m, speed {speed})'
        )


def make_wheel_road(
    road: RoadParams, wheel: RoadWheelParams, measured: MeasuredSpeed | None = None
) -> WheelRoad:
    """The road under the wheel that ``wheel`` describes, over the profile ``road`` selects.

    Parameters
    ----------
    road : RoadParams
        The profile (in time at ``vehicle_speed_m_s``, the reference speed).
    wheel : RoadWheelParams
        Axle and speed source.
    measured : MeasuredSpeed, optional
        The samples received on ``speed_topic``, for ``speed_source`` odometry or twist (the
        caller owns the subscription and adds each sample as it arrives); ignored otherwise.

    Raises
    ------
    ParameterError
        Parameters that do not fit together (the profile's or the speed table's), or a measured
        speed source without ``measured``.
    """
    wheel.check('road_generator')
    profile = make_road(road)
    speed: SpeedLaw | None = None
    if wheel.speed_source == 'profile':
        speed = SpeedProfile(wheel.speed_profile_times_s, wheel.speed_profile_m_s)
    elif wheel.speed_source in TOPIC_SPEED_SOURCES:
        if measured is None:
            raise ParameterError(
                f'road_generator: speed_source = {wheel.speed_source!r} reads the vehicle speed '
                f'from {wheel.speed_topic!r}, and no measured speed was given (offline: the '
                'samples of a bag, suspension-sim --speed-bag BAG, or speed_source parameter or '
                'profile)'
            )
        speed = measured
    return WheelRoad(profile, road.vehicle_speed_m_s, wheel.behind_m, speed)
