"""Conversions between facilitator's values and ROS 2 messages: poses, images, goal status.

Poses are planar: a heading ``yaw`` is a rotation about z, so the quaternion is
(0, 0, sin(yaw/2), cos(yaw/2)). Images are ``sensor_msgs/Image`` in ``bgr8``, ``rgb8`` or
``mono8`` (with any row padding), or ``sensor_msgs/CompressedImage`` in any format OpenCV
decodes. A frame that cannot be read raises :class:`~facilitator.perception.FrameError`.
"""

import math
from typing import Any, Final

import numpy as np

from facilitator.errors import DataFileError
from facilitator.imagefiles import decode_image
from facilitator.perception import Frame, FrameError
from facilitator_hardware.navigation import NavigationStatus, Pose

#: ``action_msgs/GoalStatus`` codes, and what each means for a drive.
GOAL_STATUS: Final[dict[int, NavigationStatus]] = {
    1: "moving",  # ACCEPTED
    2: "moving",  # EXECUTING
    3: "moving",  # CANCELING: still moving until the server says CANCELED
    4: "arrived",  # SUCCEEDED
    5: "stopped",  # CANCELED
    6: "failed",  # ABORTED
}

#: Bytes per pixel of the raw encodings the readers take.
ENCODINGS: Final = {"bgr8": 3, "rgb8": 3, "mono8": 1, "8UC3": 3, "8UC1": 1}


def yaw_of(orientation: Any) -> float:
    """The heading about z of a ``geometry_msgs/Quaternion``, in radians."""
    q = orientation
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose_of(message: Any) -> Pose:
    """The planar pose of a ``PoseStamped`` or ``PoseWithCovarianceStamped``."""
    pose = message.pose
    if hasattr(pose, "covariance"):
        pose = pose.pose
    return Pose(x=pose.position.x, y=pose.position.y, yaw=yaw_of(pose.orientation))


def pose_stamped(pose: Pose, *, frame: str, stamp: Any) -> Any:
    """``pose`` as a ``geometry_msgs/PoseStamped`` on ``frame``."""
    from geometry_msgs.msg import PoseStamped

    message = PoseStamped()
    message.header.frame_id = frame
    message.header.stamp = stamp
    _fill_pose(message.pose, pose)
    return message


def pose_with_covariance(pose: Pose, *, frame: str, stamp: Any) -> Any:
    """``pose`` as a ``geometry_msgs/PoseWithCovarianceStamped``, as AMCL publishes it."""
    from geometry_msgs.msg import PoseWithCovarianceStamped

    message = PoseWithCovarianceStamped()
    message.header.frame_id = frame
    message.header.stamp = stamp
    _fill_pose(message.pose.pose, pose)
    return message


def _fill_pose(target: Any, pose: Pose) -> None:
    target.position.x = pose.x
    target.position.y = pose.y
    target.orientation.z = math.sin(pose.yaw / 2.0)
    target.orientation.w = math.cos(pose.yaw / 2.0)


def frame_of(message: Any, *, what: str = "camera image") -> Frame:
    """The image of an ``Image`` or ``CompressedImage`` message as a BGR or grey ``uint8`` frame."""
    if hasattr(message, "encoding"):
        return _raw_frame(message, what)
    import cv2

    data = bytes(message.data)
    try:
        # A header claiming too many pixels is refused undecoded (from a subscription's
        # thread, so the C libraries' warnings are left to show).
        image = decode_image(what, data, cv2.IMREAD_UNCHANGED, quiet=False) if data else None
    except DataFileError as exc:
        raise FrameError(str(exc)) from None
    if image is None:
        raise FrameError(f"{what}: a {message.format or 'compressed'} image OpenCV cannot decode")
    if image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    return image


def _raw_frame(message: Any, what: str) -> Frame:
    channels = ENCODINGS.get(message.encoding)
    if channels is None:
        raise FrameError(
            f"{what}: encoding {message.encoding!r} is not one the readers take "
            f"({', '.join(ENCODINGS)}); publish bgr8 or a compressed image"
        )
    height, width, step = int(message.height), int(message.width), int(message.step)
    data = np.frombuffer(bytes(message.data), dtype=np.uint8)
    if height <= 0 or width <= 0 or step < width * channels or data.size < height * step:
        raise FrameError(
            f"{what}: {data.size} bytes do not hold a {width}x{height} {message.encoding} "
            f"image with rows of {step} bytes"
        )
    rows = data[: height * step].reshape(height, step)[:, : width * channels]
    image = rows.reshape(height, width, channels) if channels == 3 else rows.reshape(height, width)
    if message.encoding == "rgb8":
        image = image[:, :, ::-1]
    return np.ascontiguousarray(image)


def image_message(frame: Frame, *, frame_id: str, stamp: Any) -> Any:
    """``frame`` as a raw ``sensor_msgs/Image`` (``bgr8`` or ``mono8``)."""
    from sensor_msgs.msg import Image

    message = Image()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.height, message.width = int(frame.shape[0]), int(frame.shape[1])
    message.encoding = "bgr8" if frame.ndim == 3 else "mono8"
    message.step = int(frame.shape[1] * (3 if frame.ndim == 3 else 1))
    message.data = np.ascontiguousarray(frame).tobytes()
    return message


def compressed_message(frame: Frame, *, frame_id: str, stamp: Any, fmt: str = "png") -> Any:
    """``frame`` as a ``sensor_msgs/CompressedImage`` (``png`` or ``jpeg``)."""
    import cv2
    from sensor_msgs.msg import CompressedImage

    ok, data = cv2.imencode(f".{'jpg' if fmt == 'jpeg' else fmt}", frame)
    if not ok:
        raise FrameError(f"cannot encode a frame as {fmt}")
    message = CompressedImage()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.format = fmt
    message.data = data.tobytes()
    return message
