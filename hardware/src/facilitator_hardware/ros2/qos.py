"""The quality-of-service profiles of the topics the backend and the fake robot share.

Chosen to match what a ROS 2 robot running Nav2 offers: AMCL latches its pose and the action
server its goal status (reliable, transient local, the last one), so a late subscriber gets
them at once. Camera images are reliable: best-effort delivery of a megabyte image, sent in
fragments, loses nearly every frame on a loaded link; a camera driver that only offers
best effort is matched with ``"camera_reliability": "best_effort"`` in the robot file.
"""

from typing import Any, Literal


def latched() -> Any:
    """Reliable, transient local, the last message: a pose or a status a late joiner needs."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def commands(depth: int = 10) -> Any:
    """Reliable and volatile: goals, speech, gestures and captions, each one delivered."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)


def images(reliability: Literal["reliable", "best_effort"] = "reliable") -> Any:
    """Camera images: the newest two, reliable unless the camera only offers best effort."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    policy = (
        ReliabilityPolicy.RELIABLE if reliability == "reliable" else ReliabilityPolicy.BEST_EFFORT
    )
    return QoSProfile(depth=2, reliability=policy)
