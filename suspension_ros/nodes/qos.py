"""QoS of the loop topics, from the shared parameters."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from suspension_ros.core.scenario import SharedParams


def loop_qos(shared: SharedParams) -> QoSProfile:
    """KEEP_LAST(qos_depth) with the configured reliability and durability.

    Depth 1000 by default. At 1 kHz between two processes depth 1 lost about 0.6 % of messages on
    this machine and depth 10 none (DESIGN.md section 4), but a reliable KEEP_LAST writer drops
    what a slow reader has not acknowledged once its history is full: with depth 10 a recorder
    that fell 10 ms behind on a loaded machine lost messages. 1000 messages (1 s, a few hundred
    kB per topic) cover that. Transient-local durability lets an endpoint that matches a few
    milliseconds late still receive the first samples.
    """
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=shared.qos_depth,
        reliability=ReliabilityPolicy.RELIABLE if shared.qos_reliability == 'reliable' else ReliabilityPolicy.BEST_EFFORT,
        durability=(
            DurabilityPolicy.TRANSIENT_LOCAL if shared.qos_durability == 'transient_local' else DurabilityPolicy.VOLATILE
        ),
    )
