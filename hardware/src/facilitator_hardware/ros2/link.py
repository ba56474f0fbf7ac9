"""One ROS 2 node per process side, spinning in a thread of its own.

:class:`RosLink` owns an rclpy context, a node and an executor, so several links can live in
one process (a test's robot and its fake) and each shuts down cleanly. Callbacks run in the
link's thread; the robot stack's own thread only publishes and waits on what they store.

:func:`isolate` keeps a session on this computer: discovery limited to localhost (Kilted
ignores ``ROS_LOCALHOST_ONLY``) and a domain of its own, for the simulated room and the tests.
"""

import os
import random
import threading
from typing import Any

#: Environment variable limiting DDS discovery in ROS 2 Kilted.
DISCOVERY_RANGE = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def isolate(domain: int | None = None) -> int:
    """Limit discovery to this computer and pick a domain (random unless given or set).

    Sets the environment, so it must run before the first link of the process is made; child
    processes (the fake robot) inherit it. Returns the domain id.
    """
    os.environ[DISCOVERY_RANGE] = "LOCALHOST"
    if domain is None:
        current = os.environ.get("ROS_DOMAIN_ID", "")
        domain = int(current) if current.isdigit() else random.randint(1, 100)
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    return domain


class RosLink:
    """An rclpy context, node and executor; the executor spins in a daemon thread."""

    def __init__(self, name: str) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=_no_signal_handlers())
        try:
            self.node = rclpy.create_node(name, context=self.context)
            self.executor = SingleThreadedExecutor(context=self.context)
            self.executor.add_node(self.node)
        except BaseException:
            self.context.try_shutdown()
            raise
        self._closing = threading.Event()
        self._thread = threading.Thread(target=self._spin, name=f"ros-{name}", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while not self._closing.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except (ExternalShutdownException, RuntimeError):
            # The context was shut down from another thread while spinning: the link closes.
            return

    def now(self) -> Any:
        """The node's clock now, as a ``builtin_interfaces/Time`` message."""
        return self.node.get_clock().now().to_msg()

    def close(self) -> None:
        """Stop spinning, destroy the node and shut the context down; safe to call twice."""
        if self._closing.is_set():
            return
        self._closing.set()
        self._thread.join(timeout=2.0)
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        self.context.try_shutdown()


def _no_signal_handlers() -> Any:
    # rclpy's own SIGINT handler would shut the context down under the session's feet: staff's
    # Ctrl-C is the session's to handle (it stops the robot first).
    from rclpy.signals import SignalHandlerOptions

    return SignalHandlerOptions.NO


def stamp_seconds(stamp: Any) -> float:
    """A ``builtin_interfaces/Time`` as seconds since the epoch."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9
