"""Every hook a facilitator plugin can implement, in one place.

Plugins are modules (or objects) registered under the entry-point group ``facilitator``;
they implement these hooks with ``@facilitator.hookimpl``. Hooks use the register-callback
style: the core passes a ``register`` function and the plugin calls it once per thing it
supplies.
"""

from collections.abc import Callable

import pluggy

from facilitator.activity import Activity

PROJECT = "facilitator"

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


# --- start-up: what a plugin supplies -------------------------------------------------------


@hookspec
def facilitator_register_activities(register: Callable[[Activity], None]) -> None:
    """Register the plugin's activities by calling ``register(activity)`` for each one."""


@hookspec
def facilitator_register_robot_backends(
    register: Callable[[str, Callable[[], object]], None],
) -> None:
    """Register robot backends by calling ``register(name, factory)``; the simulator is built in."""


# --- teaching app: what a plugin shows staff ------------------------------------------------


@hookspec
def facilitator_register_panels(register: Callable[[str, Callable[[], object]], None]) -> None:
    """Register teaching-app panels by calling ``register(activity_name, factory)``.

    ``factory()`` returns a :class:`facilitator.tui.widgets.panel.ActivityPanel` (a Textual
    widget showing the activity's own state). Import Textual inside the factory, never in the
    hook, so that ``facilitator --help`` and the models stay free of it.
    """
