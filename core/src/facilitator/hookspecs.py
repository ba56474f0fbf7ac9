"""Every hook a facilitator plugin can implement, in one place, grouped by when it is called.

Plugins are modules (or objects) registered under the entry-point group ``facilitator``;
they mark their hook implementations with ``@hookimpl`` (``from facilitator import
hookimpl``; ``facilitator.hookspecs.hookimpl`` is the same marker). Hooks use the
register-callback style: the core passes a ``register`` function and the plugin calls it once
per thing it supplies. A plugin may implement any subset of the hooks, and an implementation
may take fewer arguments than the spec names.

Each hook is called at most once per plugin host, lazily, the first time the core needs what
it supplies, and again only after another plugin is registered by hand. Asking the host for
its failures gathers activities, robot backends and panels, so ``facilitator activities``
reports a broken one even before it is used.

A marked implementation whose name matches no hook below (``facilitator_register_activites``)
is reported as a failure of its plugin, naming the unknown hook, and none of that plugin's
hooks are used: a plugin that half works would hide the mistake.
"""

from collections.abc import Callable
from typing import TYPE_CHECKING

import pluggy

from facilitator import hookimpl

if TYPE_CHECKING:
    # Types only: building the command line (``facilitator --help``) loads no data model.
    from facilitator.activity import Activity
    from facilitator.cli.commands import CommandModule
    from facilitator.robot import RobotFactory
    from facilitator.tui.widgets.panel import ActivityPanel

PROJECT = hookimpl.project_name

hookspec = pluggy.HookspecMarker(PROJECT)

__all__ = [
    "PROJECT",
    "PanelFactory",
    "RegisterActivity",
    "RegisterCommand",
    "RegisterPanel",
    "RegisterRobotBackend",
    "hookimpl",
    "hookspec",
]

#: ``register(activity)``: supply one activity.
RegisterActivity = Callable[["Activity"], None]
#: ``register(name, factory)``: supply one robot backend.
RegisterRobotBackend = Callable[[str, "RobotFactory"], None]
#: ``register(module)``: supply one sub-command.
RegisterCommand = Callable[["CommandModule"], None]
#: Builds an activity's teaching-app panel; it imports Textual when called, not before.
PanelFactory = Callable[[], "ActivityPanel"]
#: ``register(activity_name, factory)``: supply the panel of one activity.
RegisterPanel = Callable[[str, PanelFactory], None]


# -------------------------------------------------------------------------------------------
# Command-line hooks: called while the command line is built
# -------------------------------------------------------------------------------------------


@hookspec
def facilitator_register_commands(register: RegisterCommand) -> None:
    """Register sub-commands by calling ``register(module)`` once for each one.

    Called when the command line is built, before any argument is parsed, so also for
    ``facilitator --help``: keep the plugin module light and import nothing heavy here.

    :param register: Takes a :class:`facilitator.cli.commands.CommandModule`: an object
        with ``add_parser(subparsers)``, which adds the command's parser and returns it, and
        ``run(args) -> int``, which imports what it needs, runs and returns the exit code.

    A plugin whose ``register`` raises is reported; the other plugins' commands remain.
    Use for a command only one activity (or one robot) has.
    """


# -------------------------------------------------------------------------------------------
# Activity hooks: called the first time an activity is asked for
# -------------------------------------------------------------------------------------------


@hookspec
def facilitator_register_activities(register: RegisterActivity) -> None:
    """Register the plugin's activities by calling ``register(activity)`` once for each one.

    Called the first time the core needs the installed activities: ``facilitator
    activities``, any command given an activity name, the teaching app, and
    :func:`facilitator.plugins.PluginHost.failures`.

    :param register: Takes an instance of :class:`facilitator.activity.Activity`. Anything
        else is reported as a failure of the plugin, as is an exception the hook raises; the
        other plugins' activities remain. Two plugins supplying an activity of one name is an
        error of the whole installation (:class:`facilitator.errors.FacilitatorError`).

    Import the activity's modules inside the hook, not at the top of the plugin module, so
    that loading plugins stays cheap.
    """


# -------------------------------------------------------------------------------------------
# Robot hooks: called the first time a robot backend is asked for
# -------------------------------------------------------------------------------------------


@hookspec
def facilitator_register_robot_backends(register: RegisterRobotBackend) -> None:
    """Register robot backends by calling ``register(name, factory)`` once for each one.

    Called the first time a command needs the list of backends (``facilitator robots``,
    ``facilitator run --robot NAME``) or the host's failures. The built-in ``simulator``
    backend is registered this way too.

    :param register: Takes the backend's name, as given to ``--robot``, and a
        :data:`facilitator.robot.RobotFactory`: ``factory(settings)`` receives a
        :class:`facilitator.robot.RobotSettings` when a session starts and returns a
        :class:`facilitator.robot.Robot`. The first line of the factory's docstring is the
        summary ``facilitator robots`` shows. A name another plugin (or the same one) took
        already is refused and reported as a failure of the later plugin, whose other
        backends remain.

    Import drivers (cameras, ROS 2, speech) inside the factory, never in the hook.
    """


# -------------------------------------------------------------------------------------------
# Teaching-app hooks: called when the teaching app opens an activity
# -------------------------------------------------------------------------------------------


@hookspec
def facilitator_register_panels(register: RegisterPanel) -> None:
    """Register teaching-app panels by calling ``register(activity_name, factory)``.

    Called when the teaching app opens an activity's session, or the host's failures are
    asked for. An activity without a panel gets a generic one listing the fields its
    observation and world state add to the core's.

    :param register: Takes the name of the activity the panel shows and a
        :data:`PanelFactory`: ``factory()`` returns a
        :class:`facilitator.tui.widgets.panel.ActivityPanel`, a Textual widget showing the
        activity's own state, called each time the app builds the panel. A factory that is
        not callable is reported as a failure of the plugin.

    Import Textual inside the factory, never in the hook, so that ``facilitator --help`` and
    the models stay free of it.
    """
