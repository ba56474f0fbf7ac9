"""The plugin host: finds installed plugins and gives typed access to what they supply.

Plugins are found only through the ``facilitator`` entry-point group, the first-party ones
exactly like a third party's. Entry points load once, lazily, on first use; a plugin that
fails to load is reported and skipped while the others keep working. Set
``FACILITATOR_BLOCK_PLUGINS`` to a comma-separated list of entry-point names to skip them.

A plugin that does not fit the hook specs is refused as a whole, whether it came through an
entry point or :meth:`PluginHost.register`: a marked hook implementation whose name matches
no spec (pluggy's ``check_pending`` rule, applied to one plugin at a time) or whose arguments
the spec does not name. Its failure names the plugin and the offending hook, and none of its
hooks are used, so that a misspelling shows instead of half a plugin working.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Mapping
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import TYPE_CHECKING

import pluggy

from facilitator import builtin, hookspecs
from facilitator.errors import FacilitatorError, UnknownActivityError
from facilitator.hookspecs import PanelFactory

if TYPE_CHECKING:
    from facilitator.activity import Activity
    from facilitator.cli.commands import CommandModule
    from facilitator.robot import RobotFactory

ENTRY_POINT_GROUP = "facilitator"
BLOCK_ENV = "FACILITATOR_BLOCK_PLUGINS"


@dataclass(frozen=True)
class BackendEntry:
    """A registered robot backend: its factory and the plugin that supplies it."""

    name: str
    factory: RobotFactory
    plugin: str

    @property
    def summary(self) -> str:
        """The first line of the factory's docstring."""
        doc = (getattr(self.factory, "__doc__", None) or "").strip()
        return doc.splitlines()[0] if doc else ""


@dataclass(frozen=True)
class PluginFailure:
    """A plugin that could not be loaded, and why."""

    name: str
    error: str


class PluginHost:
    """Typed wrapper over pluggy's ``PluginManager``; core code never calls hooks untyped."""

    def __init__(self, *, load_entry_points: bool = True) -> None:
        self._pm = pluggy.PluginManager(hookspecs.PROJECT)
        self._pm.add_hookspecs(hookspecs)
        # Built-in features are a plugin like any other (the simulator backend).
        self._pm.register(builtin, name="builtin")
        self._load_entry_points = load_entry_points
        self._loaded = False
        self._failures: list[PluginFailure] = []
        # Registration failures are found again each time the activities or backends are
        # gathered anew (after ``register``), so they are kept apart from load failures.
        self._activity_failures: list[PluginFailure] = []
        self._backend_failures: list[PluginFailure] = []
        self._panel_failures: list[PluginFailure] = []
        self._command_failures: list[PluginFailure] = []
        self._activities: dict[str, Activity] | None = None
        #: The activities as registered, by name, of those :meth:`configure` replaced.
        self._installed: dict[str, Activity] = {}
        self._backends: dict[str, BackendEntry] | None = None
        self._commands: list[CommandModule] | None = None
        self._panels: dict[str, PanelFactory] | None = None

    def register(self, plugin: object, name: str | None = None) -> None:
        """Register a plugin object directly (tests, embedding scripts).

        A plugin that does not fit the hook specs is reported in :attr:`failures` and not
        used, as an installed one would be.
        """
        self._add(plugin, name)
        self._activities = None
        self._installed = {}
        self._backends = None
        self._panels = None
        self._commands = None

    def _add(self, plugin: object, name: str | None) -> None:
        """Register ``plugin``, or refuse it whole and report why if it does not fit the specs."""
        name = name or self._pm.get_canonical_name(plugin)
        try:
            if self._pm.register(plugin, name=name) is None:
                return  # blocked
        except pluggy.PluginValidationError as exc:
            # pluggy keeps the hooks it had accepted before the one it refused.
            if self._pm.get_plugin(name) is plugin:
                self._pm.unregister(plugin)
            self._failures.append(PluginFailure(name, "; ".join(str(exc).splitlines())))
            return
        unknown = self._unknown_hooks(plugin)
        if unknown:
            self._pm.unregister(plugin)
            self._failures.append(PluginFailure(name, self._unknown_hooks_error(unknown)))

    def _unknown_hooks(self, plugin: object) -> list[str]:
        """Names of the plugin's hook implementations that match no spec (``check_pending``)."""
        return sorted(
            caller.name
            for caller in self._pm.get_hookcallers(plugin) or ()
            if not caller.has_spec()
            and any(
                impl.plugin is plugin and not impl.optionalhook for impl in caller.get_hookimpls()
            )
        )

    def _unknown_hooks_error(self, unknown: list[str]) -> str:
        specs = [
            name
            for name, caller in vars(self._pm.hook).items()
            if isinstance(caller, pluggy.HookCaller) and caller.has_spec()
        ]
        described = []
        for name in unknown:
            close = difflib.get_close_matches(name, specs, n=1)
            described.append(f"{name!r} (did you mean {close[0]!r}?)" if close else repr(name))
        hooks = "hook" if len(unknown) == 1 else "hooks"
        return (
            f"unknown {hooks} {', '.join(described)}, so none of its hooks are used; "
            "the hooks are listed in facilitator.hookspecs"
        )

    def _ensure_loaded(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        if not self._load_entry_points:
            return
        blocked = {n.strip() for n in os.environ.get(BLOCK_ENV, "").split(",") if n.strip()}
        for ep in entry_points(group=ENTRY_POINT_GROUP):
            if ep.name in blocked:
                self._pm.set_blocked(ep.name)
                continue
            if self._pm.get_plugin(ep.name) is not None or self._pm.is_blocked(ep.name):
                continue
            try:
                plugin = ep.load()
            except Exception as exc:  # a broken plugin must not stop the others
                self._failures.append(PluginFailure(ep.name, f"{type(exc).__name__}: {exc}"))
                continue
            try:
                self._add(plugin, ep.name)
            except ValueError as exc:  # pluggy: the same object under two entry-point names
                self._failures.append(PluginFailure(ep.name, f"{type(exc).__name__}: {exc}"))

    @property
    def failures(self) -> tuple[PluginFailure, ...]:
        """Plugins that failed to load, did not fit the hook specs, or failed to register.

        Asking gathers activities, robot backends and panels, so their failures are included;
        command failures are included once the command line has been built.
        """
        self.activities()
        self.robot_backends()
        self.panels()
        return (
            *self._failures,
            *self._activity_failures,
            *self._backend_failures,
            *self._panel_failures,
            *self._command_failures,
        )

    def activities(self) -> dict[str, Activity]:
        """Installed activities by name, in name order: the same whichever plugin was
        installed first."""
        self._ensure_loaded()
        if self._activities is None:
            found: dict[str, Activity] = {}
            failed: list[PluginFailure] = []

            # The contract loads with the plugins, not with the command line.
            from facilitator.activity import Activity as Contract

            def register(activity: Activity) -> None:
                if not isinstance(activity, Contract):
                    raise TypeError(f"{activity!r} is not a facilitator Activity")
                if activity.name in found:
                    raise FacilitatorError(
                        f"two plugins supply an activity named {activity.name!r}"
                    )
                found[activity.name] = activity

            for impl in self._pm.hook.facilitator_register_activities.get_hookimpls():
                try:
                    impl.function(register=register)
                except FacilitatorError:
                    raise
                except Exception as exc:
                    failed.append(PluginFailure(impl.plugin_name, f"{type(exc).__name__}: {exc}"))
            self._activities = dict(sorted(found.items()))
            self._activity_failures = failed
        return dict(self._activities)

    def activity(self, name: str) -> Activity:
        """The installed activity called ``name``."""
        activities = self.activities()
        if name in activities:
            return activities[name]
        known = ", ".join(sorted(activities)) or "none"
        why = "".join(
            f"; plugin {f.name!r} failed to load: {f.error}"
            for f in self.failures
            if f.name == name
        )
        raise UnknownActivityError(
            f"unknown activity {name!r} (installed: {known}){why}; "
            "install its plugin or run 'facilitator activities'"
        )

    def configure(self, name: str, values: Mapping[str, str]) -> Activity:
        """Set activity ``name`` up with its option ``values``, until configured again.

        Every later :meth:`activity` and :meth:`activities` gives the configured activity
        (``Activity.with_options``), so whatever a command starts (the teaching app, a robot
        session) plays with the options staff gave. No values give the installed activity
        back, as it was registered.
        """
        installed = self._installed.get(name) or self.activity(name)
        configured = installed.with_options(values) if values else installed
        assert self._activities is not None  # loaded by activity() above
        if configured is installed:
            self._installed.pop(name, None)
        else:
            self._installed[name] = installed
        self._activities[name] = configured
        return configured

    def robot_backends(self) -> dict[str, BackendEntry]:
        """Robot backends registered by plugins (the simulator built in), by name."""
        self._ensure_loaded()
        if self._backends is None:
            found: dict[str, BackendEntry] = {}
            failed: list[PluginFailure] = []
            # One plugin at a time, as for activities, so one broken backend spares the others.
            for impl in self._pm.hook.facilitator_register_robot_backends.get_hookimpls():
                mine = _BackendRegistry(impl.plugin_name, taken=found)
                try:
                    impl.function(register=mine.register)
                except Exception as exc:
                    failed.append(PluginFailure(impl.plugin_name, f"{type(exc).__name__}: {exc}"))
                found.update(mine.entries)
            self._backends, self._backend_failures = found, failed
        return dict(self._backends)

    def robot_backend(self, name: str) -> BackendEntry:
        """The robot backend called ``name``, or one clear error naming the installed ones."""
        backends = self.robot_backends()
        if name in backends:
            return backends[name]
        known = ", ".join(sorted(backends)) or "none"
        hint = (
            "; install facilitator-hardware for robot backends"
            if set(backends) <= {"simulator"}
            else ""
        )
        raise FacilitatorError(
            f"unknown robot {name!r} (installed: {known}){hint}; run 'facilitator robots'"
        )

    def commands(self) -> list[CommandModule]:
        """Sub-command modules plugins add to the command line."""
        self._ensure_loaded()
        if self._commands is None:
            found: list[CommandModule] = []
            failed: list[PluginFailure] = []
            for impl in self._pm.hook.facilitator_register_commands.get_hookimpls():
                try:
                    impl.function(register=found.append)
                except Exception as exc:
                    failed.append(PluginFailure(impl.plugin_name, f"{type(exc).__name__}: {exc}"))
            self._commands, self._command_failures = found, failed
        return list(self._commands)

    def panels(self) -> dict[str, PanelFactory]:
        """Teaching-app panel factories by activity name (see ``facilitator_register_panels``).

        Registering imports nothing heavy; a factory imports Textual only when it is called.
        """
        self._ensure_loaded()
        if self._panels is None:
            found: dict[str, PanelFactory] = {}
            failed: list[PluginFailure] = []

            def register(activity_name: str, factory: PanelFactory) -> None:
                if not callable(factory):
                    raise TypeError(f"the panel for {activity_name!r} is not callable")
                found[activity_name] = factory

            for impl in self._pm.hook.facilitator_register_panels.get_hookimpls():
                try:
                    impl.function(register=register)
                except Exception as exc:
                    failed.append(PluginFailure(impl.plugin_name, f"{type(exc).__name__}: {exc}"))
            self._panels, self._panel_failures = found, failed
        return dict(self._panels)


class _BackendRegistry:
    """The backends one plugin registers; a name another plugin took is refused."""

    def __init__(self, plugin: str, *, taken: dict[str, BackendEntry]) -> None:
        self.plugin = plugin
        self.taken = taken
        self.entries: dict[str, BackendEntry] = {}

    def register(self, name: str, factory: RobotFactory) -> None:
        if not callable(factory):
            raise TypeError(f"the robot backend {name!r} is not callable")
        owner = self.taken.get(name) or self.entries.get(name)
        if owner is not None:
            raise FacilitatorError(
                f"robot backend {name!r} is already supplied by plugin {owner.plugin!r}"
            )
        self.entries[name] = BackendEntry(name, factory, self.plugin)


_default_host: PluginHost | None = None


def default_host() -> PluginHost:
    """The process-wide host over installed plugins, created on first use."""
    global _default_host
    if _default_host is None:
        _default_host = PluginHost()
    return _default_host
