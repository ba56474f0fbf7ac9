"""The ``--option KEY=VALUE`` settings of the robot backends, checked in one place."""

from collections.abc import Iterable

from facilitator.errors import FacilitatorError
from facilitator_hardware.robot import Timing

#: The settings of :class:`~facilitator_hardware.robot.Timing` every sensed robot takes.
TIMING = ("sensor_timeout", "nav_timeout", "silence_limit", "looks", "ir_frames")


def check_known(options: dict[str, str], known: Iterable[str], robot: str) -> None:
    """One clear error for an option the backend does not take."""
    names = tuple(known)
    unknown = sorted(set(options) - set(names))
    if unknown:
        raise FacilitatorError(
            f"--option {unknown[0]}: the {robot} robot knows no such setting; "
            f"known: {', '.join(names)}"
        )


def timing(options: dict[str, str]) -> Timing:
    """The robot's waits from ``options``, the defaults where not given."""
    defaults = Timing()
    return Timing(
        sensor=number(options, "sensor_timeout", defaults.sensor),
        navigation=number(options, "nav_timeout", defaults.navigation),
        silence=number(options, "silence_limit", defaults.silence),
        looks=int(number(options, "looks", defaults.looks)),
        ir_frames=int(number(options, "ir_frames", defaults.ir_frames)),
    )


def number(options: dict[str, str], key: str, default: float) -> float:
    """Option ``key`` as a positive finite number, ``default`` if not given."""
    text = options.get(key)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise FacilitatorError(f"--option {key}={text}: must be a positive number")
    return value


def count(options: dict[str, str], key: str, default: int) -> int:
    """Option ``key`` as a whole number from 0, ``default`` if not given."""
    text = options.get(key)
    if text is None:
        return default
    if not text.strip().isdigit():
        raise FacilitatorError(f"--option {key}={text}: must be a whole number, 0 or more")
    return int(text)
