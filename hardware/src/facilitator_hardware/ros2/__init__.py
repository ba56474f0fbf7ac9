"""The ``ros2`` backend: a robot driven through ROS 2 (Nav2 navigation, camera topics).

Nothing here is imported when facilitator starts: rclpy and the message packages load when a
ROS 2 session or command begins, and where they are not installed :func:`require_rclpy` says
in one line what to install.
"""

from facilitator.errors import FacilitatorError

#: What to install when rclpy is missing.
INSTALL = "pip install 'facilitator-hardware[ros2]' (in a checkout: pip install './hardware[ros2]')"


def require_rclpy() -> None:
    """Import rclpy and the messages the backend speaks, or one clear error naming the extra."""
    try:
        import action_msgs.msg  # noqa: F401
        import geometry_msgs.msg  # noqa: F401
        import rclpy  # noqa: F401
        import sensor_msgs.msg  # noqa: F401
        import std_msgs.msg  # noqa: F401
    except ImportError as error:
        raise FacilitatorError(
            f"the ros2 robot needs ROS 2's Python client ({error.name} is missing): "
            f"install it with {INSTALL}"
        ) from None
