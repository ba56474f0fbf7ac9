"""A scripted staff member at the keyboard: plays games through the real app, key by key.

It decides like a person instructed in the activity (``Activity.instructed``), then presses
the keys a person would: Enter to accept a proposal that is right, otherwise the behavior's
key and, for a behavior aimed at a player, the player's number. Tests and benchmarks use it
to drive the teaching app through Textual's Pilot, exactly as key presses from a terminal.
"""

from collections.abc import Callable
from dataclasses import dataclass

from facilitator.models import Command, Observation


@dataclass
class KeyCount:
    """What the scripted staff member did during one game."""

    commands: int = 0
    keys: int = 0
    accepted: int = 0
    corrections: int = 0


def keys_for(app, command: Command) -> list[str]:
    """The keys that give ``command`` on the Demonstrate screen."""
    session = app.session
    keys = [session.keys[command.behavior]]
    if command.target is not None:
        seat = session.demonstration.observation.user(command.target).seat
        keys.append(str(seat + 1))
    return keys


async def give(pilot, command: Command, *, accept: bool = True) -> list[str]:
    """Give ``command`` by keys (Enter if the screen proposes exactly it); the keys pressed."""
    app = pilot.app
    screen = app.screen
    proposal = getattr(screen, "proposal", None)
    keys = ["enter"] if accept and proposal is not None and proposal.command == command else None
    keys = keys or keys_for(app, command)
    await pilot.press(*keys)
    return keys


async def play_game(
    pilot,
    *,
    accept: bool = True,
    wait_for_learning: bool = True,
    decide: Callable[[Observation], Command] | None = None,
) -> KeyCount:
    """Play the current game to its end with the instructed commands (or those ``decide``
    chooses, as a teacher of another style would); what it took."""
    app = pilot.app
    session = app.session
    decide = decide or session.activity.instructed
    count = KeyCount()
    while not session.demonstration.done:
        if wait_for_learning:
            await app.workers.wait_for_complete()
            await pilot.pause()
        command = decide(session.demonstration.observation)
        proposal = getattr(app.screen, "proposal", None)
        keys = await give(pilot, command, accept=accept)
        count.commands += 1
        count.keys += len(keys)
        if proposal is not None:
            if proposal.command == command:
                count.accepted += 1
            else:
                count.corrections += 1
    return count
