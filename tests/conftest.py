"""Fixtures shared by the test modules."""

import random

import pytest


@pytest.fixture(scope="session")
def ros_domain() -> int:
    """A random ROS 2 domain for this test run, with discovery limited to this computer.

    Chosen afresh even where ``ROS_DOMAIN_ID`` is set, so a run never meets a robot (or
    another run) on the developer's own domain.
    """
    from facilitator_hardware.ros2.link import isolate

    return isolate(random.randint(1, 100))
