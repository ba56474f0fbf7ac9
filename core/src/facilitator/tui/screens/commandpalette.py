"""The command palette (ctrl+p): every behavior and every action of the app, found by name.

Textual's :class:`~textual.command.CommandPalette` asks each :class:`~textual.command.Provider`
for commands: with nothing typed it lists those worth discovering (the behaviors and the
screen's actions); as staff type, it searches every command, including each behavior aimed at
each player by name ("go to Ruth"). A behavior chosen here is given exactly as by its key, so
it is asked about first in the same cases, and a behavior aimed at a player without one asks
which player.
"""

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

from textual.command import DiscoveryHit, Hit, Hits, Provider

from facilitator.models import Command
from facilitator.tui.commands import aimed

if TYPE_CHECKING:
    from facilitator.tui.screens.demonstrate import DemonstrateScreen


@dataclass(frozen=True)
class PaletteCommand:
    """One command of the palette: its name, what it does, and whether to list it unasked."""

    name: str
    help: str
    run: Callable[[], object]
    discover: bool = True


def demonstrate_commands(screen: "DemonstrateScreen") -> Iterator[PaletteCommand]:
    """The behaviors (and each aimed at each player) and the actions of the Demonstrate screen."""
    session, demo = screen.session, screen.demo
    if not demo.done:
        for behavior in session.repertoire.behaviors:
            key = session.keys[behavior.name]
            what = behavior.description or behavior.title
            if behavior.target == "none":
                yield PaletteCommand(
                    behavior.label, f"key {key} · {what}", partial(screen.choose, behavior.name)
                )
                continue
            yield PaletteCommand(
                f"{behavior.label} …",
                f"key {key}, then the player · {what}",
                partial(screen.choose, behavior.name),
            )
            for user in demo.observation.users:
                command = Command(behavior=behavior.name, target=user.id)
                yield PaletteCommand(
                    aimed(behavior.label, user.name),
                    f"key {key}, then {user.seat + 1} · {what}",
                    partial(screen.give, command),
                    discover=False,
                )
    actions = (
        ("Undo the last step", "Backspace or ctrl+z", screen.action_undo, bool(demo.steps)),
        ("Redo the step undone", "ctrl+y", screen.action_redo, demo.redoable is not None),
        ("Save the game", "ctrl+s", screen.action_save, demo.done and not demo.finished),
        ("Type a command", "/", screen.action_type, not demo.done),
        ("Speak a command", "Space", screen.action_listen, not demo.done),
        ("New game", "ctrl+n · set up another game", screen.action_new_game, True),
    )
    for name, keys, run, offered in actions:
        if offered:
            yield PaletteCommand(name, keys, run)


class TeachingCommands(Provider):
    """The palette's commands: the screen's own, then the app's."""

    def _commands(self) -> list[PaletteCommand]:
        from facilitator.tui.screens.demonstrate import DemonstrateScreen

        app = self.app
        commands = []
        if isinstance(self.screen, DemonstrateScreen):
            commands += list(demonstrate_commands(self.screen))
        everywhere = getattr(app, "palette_commands", None)
        if everywhere is not None:
            commands += list(everywhere(self.screen))
        return commands

    async def discover(self) -> Hits:
        """Every command worth listing before anything is typed."""
        for command in self._commands():
            if command.discover:
                yield DiscoveryHit(command.name, command.run, help=command.help)

    async def search(self, query: str) -> Hits:
        """Every command whose name matches what was typed, best first."""
        matcher = self.matcher(query)
        for command in self._commands():
            score = matcher.match(command.name)
            if score > 0:
                yield Hit(score, matcher.highlight(command.name), command.run, help=command.help)
