"""The room drawn as text: the robot and each player where they are, seen and true state apart.

The front of the room (the robot's home) is at the top, the players' row at the bottom, seats
from left to right. Under each player come, first, what the robot observes (assistance
request, activity state) and then, below a rule, what only the simulator knows (the true
activity state, whether the robot could see it). Beside a player, the robot stands on the row
just above them; its caption (what it did last) names the player that was aimed at. The plan
is made of runs of text with a *role* each ("robot", "request", ...); the room widget maps
roles to theme styles.
"""

from collections.abc import Sequence
from dataclasses import dataclass

from facilitator.models import OCCLUDED, Observation, WorldState
from facilitator.tui.commands import aimed

#: A run of text and its role; a line is a list of runs.
Run = tuple[str, str]
Line = list[Run]

ROBOT = "◆"
PLAYER_LINES = 4
TRUTH_LINES = 4


def words(state: str) -> str:
    """An activity state as words: ``missing_numbers`` → ``missing numbers``."""
    return state.replace("_", " ")


def ordinal(n: int) -> str:
    """1 → 1st, 2 → 2nd, 11 → 11th."""
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


class _Grid:
    """A fixed-size block of characters, each with a role."""

    def __init__(self, width: int, height: int) -> None:
        self.width = width
        self.cells = [[(" ", "") for _ in range(width)] for _ in range(height)]

    def put(self, row: int, col: int, text: str, role: str) -> None:
        """Write ``text`` from (``row``, ``col``); what falls outside is dropped."""
        if not 0 <= row < len(self.cells):
            return
        for i, char in enumerate(text):
            if 0 <= col + i < self.width:
                self.cells[row][col + i] = (char, role)

    def lines(self) -> list[Line]:
        """Each row as runs of text sharing a role."""
        out: list[Line] = []
        for row in self.cells:
            runs: Line = []
            for char, role in row:
                if runs and runs[-1][1] == role:
                    runs[-1] = (runs[-1][0] + char, role)
                else:
                    runs.append((char, role))
            out.append(runs)
        return out


def _fit(text: str, width: int) -> str:
    return text if len(text) <= width else text[: max(0, width - 1)] + "…"


def _wrap(text: str, width: int, lines: int = 2) -> list[str]:
    """``text`` on at most ``lines`` lines of ``width``, broken between words where it can."""
    out: list[str] = []
    current = ""
    for word in text.split():
        joined = f"{current} {word}" if current else word
        if len(joined) <= width or not current:
            current = joined
        else:
            out.append(current)
            current = word
    out.append(current)
    if len(out) > lines:
        out = [*out[: lines - 1], " ".join(out[lines - 1 :])]
    return [_fit(line, width) for line in out]


def _asks(place: int, width: int) -> str:
    """A request and its place in the queue, as long as ``width`` allows: the place is kept."""
    for text in (f"asks {ordinal(place)}", f"ask {place}", f"ask{place}", f"?{place}"):
        if len(text) <= width:
            return text
    return _fit(f"?{place}", width)


@dataclass(frozen=True)
class _Column:
    left: int
    width: int

    @property
    def centre(self) -> int:
        """The column in the middle."""
        return self.left + self.width // 2


def _columns(count: int, width: int) -> list[_Column]:
    # One cell of margin on the left keeps the first name off the border.
    span = max(1, (width - 1) // max(1, count))
    used = span * count
    start = 1 + max(0, (width - 1 - used) // 2)
    return [_Column(start + i * span, max(1, span - 1)) for i in range(count)]


def plan(
    observation: Observation,
    world: WorldState | None,
    width: int,
    height: int,
    *,
    robot_says: str = "",
) -> list[Line]:
    """The room as ``height`` lines of ``width`` cells (fewer lines if ``height`` is small).

    ``world`` is the simulator's truth (None on a real robot, where nobody knows it);
    ``robot_says`` is a caption drawn beside the robot (its last behavior).
    """
    width = max(10, width)
    users = sorted(observation.users, key=lambda u: (u.location.y, u.seat))
    truth = {u.id: u for u in world.users} if world is not None else {}
    below = PLAYER_LINES + (TRUTH_LINES if truth else 0)
    lane = max(2, height - below)
    grid = _Grid(width, lane + below)
    columns = dict(zip((u.id for u in users), _columns(len(users), width), strict=True))

    # The robot: its row from how far forward it is, its column from its side-to-side place.
    robot = observation.robot
    xs = [u.location.x for u in users]
    far = max(xs) if max(xs) > 0 else 1.0
    row = round(max(0.0, min(1.0, robot.location.x / far)) * (lane - 1))
    if robot.at_user in columns:
        col = columns[robot.at_user].centre
        # Beside a player it stands on the row just above them, however tall the room is.
        row = lane - 1
    else:
        ys = [u.location.y for u in users]
        lo, hi = min(ys), max(ys)
        first, last = columns[users[0].id].centre, columns[users[-1].id].centre
        share = 0.5 if hi == lo else (robot.location.y - lo) / (hi - lo)
        col = round(first + max(0.0, min(1.0, share)) * (last - first))
    label = f"{ROBOT} Robot"
    start = max(0, min(col - 1, width - len(label)))
    grid.put(row, start, label, "robot")
    robot_says = _naming_target(robot_says, observation)
    if robot_says:
        # The caption goes where there is more room, so the robot itself stays in its place.
        right = width - start - len(label) - 1
        if len(robot_says) <= right or right >= start - 1:
            grid.put(row, start + len(label) + 1, _fit(robot_says, right), "says")
        else:
            text = _fit(robot_says, start - 1)
            grid.put(row, start - 1 - len(text), text, "says")

    queue = [u.id for u in observation.requests]
    top = lane
    for user in users:
        c = columns[user.id]
        beside = robot.at_user == user.id
        label = _fit(f"{user.seat + 1} {user.name}", c.width)
        grid.put(top, c.left, label, "beside" if beside else "name")
        if user.id in queue:
            grid.put(top + 1, c.left, _asks(queue.index(user.id) + 1, c.width), "request")
        else:
            grid.put(top + 1, c.left, "no request" if c.width >= 10 else "—", "muted")
        seen = user.activity_state
        role = "muted" if seen == OCCLUDED else "seen"
        for i, text in enumerate(_wrap(words(seen), c.width)):
            grid.put(top + 2 + i, c.left, text, role)
    if truth:
        rule = ("╌ only the simulator knows " + "╌" * width)[:width]
        grid.put(top + PLAYER_LINES, 0, rule, "rule")
        for user in users:
            c = columns[user.id]
            true = truth[user.id]
            for i, text in enumerate(_wrap(words(true.activity_state), c.width)):
                grid.put(top + PLAYER_LINES + 1 + i, c.left, text, "truth")
            view = ("in view" if c.width >= 7 else "view") if true.visible else "hidden"
            grid.put(top + PLAYER_LINES + 3, c.left, _fit(view, c.width), "truth")
    return grid.lines()


def _naming_target(says: str, observation: Observation) -> str:
    """The caption with the player the robot's last behavior aimed at, if it leaves them out.

    A caption may end in an unsure mark (" ?"), which stays last.
    """
    last = observation.robot.last_command
    if not says or last is None or last.target not in observation.user_ids:
        return says
    name = observation.user(last.target).name
    if name in says:
        return says
    base, mark = (says[:-2], " ?") if says.endswith(" ?") else (says, "")
    return aimed(base, name) + mark


def legend(has_truth: bool) -> Sequence[str]:
    """What the room's lines mean, for the help screen."""
    out = [
        "number and name: the player (underlined when the robot is beside them)",
        "asks Nth (or ask N, where room is short): pressed the assistance button, Nth in the queue",
        "state: the player's activity state as the robot observes it",
    ]
    if has_truth:
        out.append(
            "below the rule: the true state, and whether it is in the robot's view or hidden"
        )
    return out
