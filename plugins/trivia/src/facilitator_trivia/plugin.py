"""The entry point: registers Trivia, its teaching-app panel and its question-file check."""

from collections.abc import Callable

from facilitator.hookspecs import RegisterActivity, RegisterCommand, hookimpl


@hookimpl
def facilitator_register_activities(register: RegisterActivity) -> None:
    """Supply the Trivia activity, asking from the bank the environment names.

    The bank is read here, when the activity is first asked for, so a bad staff file stops
    any command (and the teaching app, before its first screen) with one line per bad row
    and exit code 2, rather than in the middle of a game.
    """
    from facilitator_trivia.activity import TriviaActivity
    from facilitator_trivia.questions import bank_from_environment

    register(TriviaActivity(bank_from_environment()))


def _panel() -> object:
    # Textual is imported here, when the teaching app builds the panel, not at plugin load.
    from facilitator_trivia.panel import make_panel

    return make_panel()


@hookimpl
def facilitator_register_panels(register: Callable[[str, Callable[[], object]], None]) -> None:
    """Supply Trivia's panel for the teaching app: the question, each team's card, scores."""
    register("trivia", _panel)


@hookimpl
def facilitator_register_commands(register: RegisterCommand) -> None:
    """Supply ``facilitator trivia-questions FILE``, which checks a staff question file."""
    from facilitator_trivia import command

    register(command)
