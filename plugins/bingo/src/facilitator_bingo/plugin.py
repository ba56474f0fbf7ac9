"""The entry point: registers the Bingo activity with facilitator."""

from collections.abc import Callable

from facilitator.activity import Activity
from facilitator.hookspecs import hookimpl


@hookimpl
def facilitator_register_activities(register: Callable[[Activity], None]) -> None:
    """Supply the Bingo activity."""
    from facilitator_bingo.activity import BingoActivity

    register(BingoActivity())
