"""Guided teaching on the Demonstrate screen: learn after every step, propose the next command.

The policy is learned again in a worker thread after each step, from the folder's other
demonstrations and the game so far; the latest one proposes the next command, which the
palette highlights and the status line offers to Enter. A result that arrives after a newer
step was given is dropped.
"""

from typing import TYPE_CHECKING

from textual import work
from textual.worker import get_current_worker

from facilitator.errors import FacilitatorError
from facilitator.tui.guidance import learn_policy
from facilitator.tui.widgets.palette import BehaviorPalette

if TYPE_CHECKING:
    from textual.screen import Screen

    from facilitator.models import Trajectory
    from facilitator.policy import Decision
    from facilitator.tui.demonstration import Demonstration
    from facilitator.tui.session import ActivitySession

    # To the type checker the mixin is the screen it is mixed into; at run time a plain class.
    _Host = Screen[None]
else:
    _Host = object


class GuidedTeaching(_Host):
    """Mixin for the Demonstrate screen: the live policy and its proposal.

    The screen supplies ``session``, ``demo``, ``say`` and ``_show_status``.
    """

    if TYPE_CHECKING:
        session: ActivitySession
        demo: Demonstration

        def say(self, message: str, error: bool = False) -> None: ...
        def _show_status(self) -> None: ...

    proposal: "Decision | None" = None
    _generation = 0
    #: The folder's other demonstrations, loaded once for live learning.
    _others: "list[Trajectory] | None" = None

    def _relearn(self) -> None:
        self._generation += 1
        self._learn(self._generation, self.demo.trajectory)

    @work(thread=True, exclusive=True, group="learn")
    def _learn(self, generation: int, current: "Trajectory") -> None:
        if self._others is None:
            self._others = self.session.other_demonstrations()
        try:
            policy = learn_policy(self.session.activity, [*self._others, current])
        except FacilitatorError as exc:
            self.app.call_from_thread(self.say, f"Could not learn: {exc}", True)
            return
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._learned, generation, policy)

    def _learned(self, generation: int, policy) -> None:
        if generation != self._generation or policy is None:
            return
        self.session.guidance.policy = policy
        self._update_proposal()

    def _update_proposal(self) -> None:
        guidance = self.session.guidance
        self.proposal = guidance.propose(self.demo.observation)
        palette = self.query_one("#palette", BehaviorPalette)
        palette.propose(self.proposal.command.behavior if self.proposal else None)
        self.query_one("#palette-box").border_subtitle = (
            guidance.summary() if guidance.enabled else ""
        )
        self._show_status()
