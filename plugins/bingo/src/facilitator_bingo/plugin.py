"""The entry point: registers the Bingo activity (and its teaching-app panel) with facilitator."""

from collections.abc import Callable

from facilitator.hookspecs import RegisterActivity, hookimpl


@hookimpl
def facilitator_register_activities(register: RegisterActivity) -> None:
    """Supply the Bingo activity."""
    from facilitator_bingo.activity import BingoActivity

    register(BingoActivity())


def _panel() -> object:
    # Textual is imported here, when the teaching app builds the panel, not at plugin load.
    from facilitator_bingo.panel import make_panel

    return make_panel()


@hookimpl
def facilitator_register_panels(register: Callable[[str, Callable[[], object]], None]) -> None:
    """Supply Bingo's panel for the teaching app: called numbers and the players' cards."""
    register("bingo", _panel)
