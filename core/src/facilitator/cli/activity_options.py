"""The options installed activities add to a command, each activity's in a group of its own.

A command calls :func:`add_options` once its own arguments are in place, naming where the
options come from (an activity's :meth:`~facilitator.activity.Activity.options`, or its
reader's :meth:`~facilitator.perception.Perception.reader_options`); when it runs,
:func:`values_of` gives the values typed for the activity named, as text, refusing options of
another activity. Building the parser never fails for one plugin's mistake: an activity whose
options cannot be added (a name already taken, a hook that raises) is recorded with the reason,
which the command reports in one line when that activity is named.
"""

import argparse
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, cast

from facilitator.errors import FacilitatorError

if TYPE_CHECKING:  # the contract loads only when the parser is built or the command runs
    from facilitator.activity import Activity
    from facilitator.options import ActivityOption

#: Where a command's activity options come from: the activity's own, or its reader's.
Source = Callable[["Activity"], tuple["ActivityOption", ...]]


@dataclass(frozen=True)
class OfferedOption:
    """An option an activity added: whose it is and where argparse puts its value."""

    activity: str
    option: "ActivityOption"
    dest: str


@dataclass(frozen=True)
class OfferedOptions:
    """The options the installed activities add to one command, and those refused.

    ``failures`` maps an activity's name to why its options could not be added.
    """

    offered: tuple[OfferedOption, ...] = ()
    failures: Mapping[str, str] = field(default_factory=dict)

    def given(self, args: argparse.Namespace) -> tuple[OfferedOption, ...]:
        """The options given on the command line, in the order they were added."""
        return tuple(o for o in self.offered if getattr(args, o.dest, None) is not None)

    def of(self, activity: str) -> tuple[OfferedOption, ...]:
        """The options ``activity`` added."""
        return tuple(o for o in self.offered if o.activity == activity)


def own_options(activity: "Activity") -> tuple["ActivityOption", ...]:
    """The options ``activity`` takes when it sets up games (Trivia's ``--questions``)."""
    return _checked(activity.options())


def reader_options(activity: "Activity") -> tuple["ActivityOption", ...]:
    """The options of ``activity``'s reader; () for an activity without perception."""
    from facilitator.perception import Perception

    hooks = activity.perception() if hasattr(activity, "perception") else None
    if not isinstance(hooks, Perception):
        return ()  # no perception: naming the activity says so in one line
    return _checked(hooks.reader_options())


def _checked(options: Iterable[object]) -> tuple["ActivityOption", ...]:
    """``options`` as returned by a plugin, each checked to be an :class:`ActivityOption`."""
    from facilitator.options import ActivityOption

    found = tuple(options)
    for option in found:
        if not isinstance(option, ActivityOption):
            raise TypeError(f"{option!r} is not a facilitator.options.ActivityOption")
    return cast(tuple[ActivityOption, ...], found)


def add_options(
    parser: argparse.ArgumentParser, *, command: str, source: Source = own_options
) -> None:
    """Add each installed activity's options from ``source`` to ``parser``, which keeps them.

    The command's own options must be added first: a plugin cannot take their names.
    """
    from facilitator.plugins import default_host

    try:
        activities = default_host().activities()
    except FacilitatorError:  # a broken installation; naming any activity reports it
        activities = {}
    taken = {
        flag: f"an option of the {command} command itself"
        for action in parser._actions  # argparse keeps no public list of its option strings
        for flag in action.option_strings
    }
    offered: list[OfferedOption] = []
    failures: dict[str, str] = {}
    for name, activity in activities.items():
        try:
            options = source(activity)
        except Exception as exc:  # a plugin's bug must not stop the command line
            failures[name] = (
                f"its options cannot be read ({type(exc).__name__}: {exc}); its plugin must be "
                "fixed"
            )
            continue
        clash = _clash(options, taken)
        if clash is not None:
            failures[name] = clash
            continue
        if not options:
            continue
        group = parser.add_argument_group(
            f"{activity.title} options", f"only with 'facilitator {command} {name}'"
        )
        for option in options:
            dest = f"activity_option:{name}:{option.name}"
            # argparse formats help with %; a plugin's "50 %" must print as written.
            group.add_argument(
                option.flag,
                dest=dest,
                default=None,
                metavar=option.metavar,
                help=option.help.replace("%", "%%"),
            )
            taken[option.flag] = f"an option of activity {name!r}"
            offered.append(OfferedOption(name, option, dest))
    parser.set_defaults(activity_options=OfferedOptions(tuple(offered), failures))


def _clash(options: tuple["ActivityOption", ...], taken: Mapping[str, str]) -> str | None:
    """Why ``options`` cannot be added beside those ``taken``, or None if they can."""
    seen: set[str] = set()
    for option in options:
        if option.flag in taken:
            return (
                f"its option {option.flag} is already {taken[option.flag]}; its plugin must "
                "give the option a name of its own"
            )
        if option.flag in seen:
            return f"it declares the option {option.flag} twice; its plugin must declare it once"
        seen.add(option.flag)
    return None


def values_of(args: argparse.Namespace, name: str, *, purpose: str) -> dict[str, str]:
    """The values of ``name``'s options given, by option name; one clear error for any option
    that is not its own, or when its options could not be added (``purpose`` says for what:
    "read images")."""
    table: OfferedOptions = getattr(args, "activity_options", OfferedOptions())
    if name in table.failures:
        raise FacilitatorError(f"activity {name!r} cannot {purpose}: {table.failures[name]}")
    given = table.given(args)
    foreign = [o for o in given if o.activity != name]
    if foreign:
        first = foreign[0]
        own = ", ".join(o.option.flag for o in table.of(name)) or "none"
        raise FacilitatorError(
            f"{first.option.flag} is an option of activity {first.activity!r}, not of "
            f"{name!r} (its own options: {own}); leave it out"
        )
    return {o.option.name: getattr(args, o.dest) for o in given}
