"""Options an activity adds to the command line: ``--questions FILE``, ``--called 5,12,33``.

An activity declares an :class:`ActivityOption` for each thing staff may tell it on the
command line. Two kinds exist:

- an activity's own options (:meth:`facilitator.activity.Activity.options`), taken by every
  command that sets up games — ``demo``, ``facilitate``, ``experiment``, ``teach`` and
  ``run`` — and applied with :meth:`~facilitator.activity.Activity.with_options` (Trivia's
  question bank);
- its reader's options (:meth:`facilitator.perception.Perception.reader_options`), taken by
  ``facilitator perceive`` and folded into the observation the reader judges against (Bingo's
  numbers called so far).

A command lists each installed activity's options in a group of its own in ``--help``, hands
the values over as typed (the activity checks them, one
:class:`~facilitator.errors.FacilitatorError` for a bad one), refuses an option given with
another activity, and reports an activity whose option name is already taken as a failure of
its plugin, without stopping the others.
"""

from pydantic import Field

from facilitator.models import FrozenModel


class ActivityOption(FrozenModel):
    """One command-line option an activity offers: ``--NAME METAVAR``, with its help line."""

    #: The option's name without the dashes: ``questions`` gives ``--questions``.
    name: str = Field(pattern=r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
    #: What ``--help`` shows for the value, e.g. ``FILE`` or ``N,N,...``: no spaces or
    #: brackets, which argparse's usage line cannot wrap.
    metavar: str = Field(default="VALUE", pattern=r"^[^\s\[\]()]+$")
    #: One line for ``--help``: what the value means and its default.
    help: str = Field(min_length=1)

    @property
    def flag(self) -> str:
        """The option as typed on the command line: ``--questions``."""
        return f"--{self.name}"
