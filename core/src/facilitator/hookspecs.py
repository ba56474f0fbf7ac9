"""Every hook a facilitator plugin can implement, in one place.

Plugins are modules (or objects) registered under the entry-point group ``facilitator``;
they implement these hooks with ``@facilitator.hookimpl``. Hooks use the register-callback
style: the core passes a ``register`` function and the plugin calls it once per thing it
supplies.
"""

from collections.abc import Callable
from typing import TYPE_CHECKING

import pluggy

from facilitator.activity import Activity

if TYPE_CHECKING:
    from facilitator.cli.commands import CommandModule
    from facilitator.robot import RobotFactory

PROJECT = "facilitator"

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


# --- start-up: what a plugin supplies -------------------------------------------------------


@hookspec
def facilitator_register_activities(register: Callable[[Activity], None]) -> None:
    """Register the plugin's activities by calling ``register(activity)`` for each one."""


@hookspec
def facilitator_register_robot_backends(register: "Callable[[str, RobotFactory], None]") -> None:
    """Register robot backends by calling ``register(name, factory)`` for each one.

    Called the first time a command needs the list of backends (``facilitator robots``,
    ``facilitator run --robot NAME``). ``factory(settings)`` receives a
    :class:`facilitator.robot.RobotSettings` when a session starts and returns a
    :class:`facilitator.robot.Robot`; the first line of its docstring is the summary
    ``facilitator robots`` shows. Import drivers inside the factory, never in the hook. Two
    backends of one name are reported as a failure of the later plugin. The built-in
    ``simulator`` backend is registered this way too.
    """


# --- command line: what a plugin adds ---------------------------------------------------------


@hookspec
def facilitator_register_commands(register: "Callable[[CommandModule], None]") -> None:
    """Register sub-commands by calling ``register(module)`` for each one.

    Called when the command line is built, so also for ``facilitator --help``: keep the
    plugin module light. ``module`` has ``add_parser(subparsers)``, which adds the command's
    parser and returns it, and ``run(args) -> int``, which imports what it needs and runs.
    """


# --- teaching app: what a plugin shows staff ------------------------------------------------


@hookspec
def facilitator_register_panels(register: Callable[[str, Callable[[], object]], None]) -> None:
    """Register teaching-app panels by calling ``register(activity_name, factory)``.

    ``factory()`` returns a :class:`facilitator.tui.widgets.panel.ActivityPanel` (a Textual
    widget showing the activity's own state). Import Textual inside the factory, never in the
    hook, so that ``facilitator --help`` and the models stay free of it.
    """
