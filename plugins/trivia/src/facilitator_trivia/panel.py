"""Trivia's panel in the teaching app: the question, every team's answer card and the scores.

The question shows with its four options and, once revealed, the right one marked. Each team
has a line: its score, what the robot reads of its card (the letter, *thinking*, *waiting*
or *occluded*), whether it asked for a hint, and — apart, in italics — what only the
simulator knows (the letter on a card the robot cannot read). Under the teams, what Trivia's
usual rules count (the time left to answer, the questions asked, the teams still to praise or
console), so staff see what the robot will be judged on. Imported only when the app starts,
since it needs Textual.
"""

from textual.app import ComposeResult
from textual.content import Content
from textual.widgets import Static

from facilitator.models import OCCLUDED, Observation, WorldState
from facilitator.tui.widgets.panel import ActivityPanel, RuleReadings
from facilitator_trivia import instructed
from facilitator_trivia.questions import LETTERS
from facilitator_trivia.world import ANSWERED, TriviaObservation, TriviaWorld


def question_lines(observation: TriviaObservation) -> list[Content]:
    """The current question, its options, and the right one once it is revealed."""
    if not observation.asked:
        return [Content.styled("No question asked yet", "$foreground-muted")]
    state = "open" if observation.question_open else "answer revealed"
    head = Content.styled(f"Question {observation.asked} of {observation.rounds} ({state})", "bold")
    lines = [head, Content(observation.question)]
    for letter, text in zip(LETTERS, observation.options, strict=False):
        if letter == observation.correct:
            lines.append(Content.styled(f" ✓ {letter}  {text}", "bold $text-success"))
        else:
            lines.append(Content(f"   {letter}  {text}"))
    if observation.question_open:
        lines.append(Content.styled(f"time left: {observation.time_left} turn(s)", "italic"))
    return lines


def team_line(observation: TriviaObservation, index: int, world: TriviaWorld | None) -> Content:
    """One team: name, score, the card as the robot reads it, and what only the simulator knows."""
    user = observation.users[index]
    beside = observation.robot.at_user == user.id
    name = Content.styled(
        f"{user.seat + 1} {user.name}"[:14].ljust(14), "bold underline" if beside else "bold"
    )
    score = observation.scores[index] if index < len(observation.scores) else 0
    letter = observation.answers[index] if index < len(observation.answers) else None
    if user.activity_state == ANSWERED and letter is not None:
        right = observation.correct is not None and letter == observation.correct
        style = "bold $text-success" if right else "bold"
        if observation.correct is not None and not right:
            style = "bold $text-error"
        seen = Content.styled(f"card {letter}", style)
    else:
        muted = user.activity_state == OCCLUDED
        seen = Content.styled(
            user.activity_state, "$text-warning" if muted else "$foreground-muted"
        )
    parts = [name, Content(f" {score:>2} pts  "), seen]
    if user.assistance_request:
        parts.append(Content.styled("  asks for a hint", "bold $text-warning"))
    if user.id in observation.feedback:
        parts.append(Content.styled("  ✓ told", "$foreground-muted"))
    if world is not None and user.activity_state == OCCLUDED:
        held = world.cards[index]
        parts.append(Content.styled(f"  (true: card {held})", "italic $text-secondary"))
    return Content.assemble(*parts)


class TriviaPanel(ActivityPanel):
    """The question and each team's answer and score, updated after every step."""

    DEFAULT_CSS = """
    TriviaPanel #question { margin-bottom: 1; }
    TriviaPanel #teams { height: auto; margin-bottom: 1; }
    """

    def compose(self) -> ComposeResult:
        yield Static(id="question")
        yield Static(id="teams")
        yield RuleReadings(instructed.TABLE, title="What the usual rules count", id="readings")

    def show(self, observation: Observation, world: WorldState | None) -> None:
        """Show the question and the teams after a step."""
        if not isinstance(observation, TriviaObservation):
            return
        truth = world if isinstance(world, TriviaWorld) else None
        self.query_one("#question", Static).update(Content("\n").join(question_lines(observation)))
        header = Content.styled("Teams", "bold")
        lines = [header] + [team_line(observation, i, truth) for i in range(len(observation.users))]
        self.query_one("#teams", Static).update(Content("\n").join(lines))
        self.query_one("#readings", RuleReadings).show(observation)


def make_panel() -> TriviaPanel:
    """The panel factory registered with the teaching app."""
    return TriviaPanel()
