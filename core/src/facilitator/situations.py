"""Declarative situation tables: an activity's Table I written once, as data.

A :class:`SituationTable` is an ordered tuple of :class:`Situation`\\ s. Each says when it
holds (a predicate over the observation), its Table I label (activity state, assistance
request, observed user state), the behavior an instructed person gives in it and how that
behavior's target is picked. An activity's ``instructed``, ``label`` and ``table_rows`` all
follow from the one table — the first situation that holds wins — so they cannot disagree.

Rows are matched in priority order (greeting before anything else, help before the next
question), which is seldom the order a paper prints its table in; ``display_order`` gives
that order for :meth:`SituationTable.table_rows` without changing which situation wins.

Predicates and target pickers decide only from the observation, as the activity contract
asks, so a learned policy can match the table exactly.

What staff are told about the table comes from it too: each situation says in plain words
when it holds (``description``), and the table lists the quantities its predicates read
(:class:`Quantity`, such as the numbers called since the last joke), so the teaching app can
show them beside the game while staff teach — the robot is never judged on a rule staff
cannot see. :meth:`SituationTable.replacing` gives a table with one situation changed, for a
teacher whose own style differs from the instructed one.
"""

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Final, Generic, TypeVar

from facilitator.activity import StateLabel, TableRow
from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, Command, Observation, ObsT

#: The assistance-request column of Table I: a user asks for assistance, or nobody does.
AR: Final = "AR"
ANR: Final = "ANR"

# A rule written for any observation serves every activity's: targets are contravariant.
ObsContra = TypeVar("ObsContra", bound=Observation, contravariant=True)


@dataclass(frozen=True, slots=True)
class Target(Generic[ObsContra]):
    """How a situation's behavior picks its target: a named rule over the observation.

    ``pick`` returns a user id, or None for a behavior aimed at nobody. ``name`` says the
    rule in words, for documentation and error messages.
    """

    name: str
    pick: Callable[[ObsContra], str | None]

    def __call__(self, observation: ObsContra) -> str | None:
        """The id of the user the behavior is aimed at in ``observation``, or None."""
        return self.pick(observation)


def _nobody(observation: Observation) -> str | None:
    return None


def _beside(observation: Observation) -> str | None:
    beside = observation.beside
    return None if beside is None else beside.id


def _longest_waiting(observation: Observation) -> str | None:
    requests = observation.requests
    return requests[0].id if requests else None


#: The behavior is aimed at nobody.
NO_TARGET: Final[Target[Observation]] = Target("nobody", _nobody)
#: The user the robot stands beside.
BESIDE: Final[Target[Observation]] = Target("the user beside the robot", _beside)
#: The user who has waited longest for assistance (ties by seat).
LONGEST_WAITING: Final[Target[Observation]] = Target(
    "the user who has waited longest", _longest_waiting
)


def first_user(name: str, chooses: Callable[[ObsT, str], bool]) -> Target[ObsT]:
    """A target rule: the first user in seat order for whom ``chooses(observation, id)``."""

    def pick(observation: ObsT) -> str | None:
        return next((u.id for u in observation.users if chooses(observation, u.id)), None)

    return Target(name, pick)


def label(activity_state: str, request: str = ANR, user_state: str = OCCLUDED) -> StateLabel:
    """A Table I label; the user state defaults to *occluded*, as in the paper's own rows."""
    return StateLabel(
        activity_state=activity_state, assistance_request=request, user_activity_state=user_state
    )


@dataclass(frozen=True, slots=True)
class Situation(Generic[ObsT]):
    """One row of an activity's Table I and when it holds.

    ``name`` identifies the situation in the table (and orders the printed rows);
    ``when`` is the predicate over the observation; ``label`` and ``behavior`` are the
    row's columns; ``target`` picks whom the behavior is aimed at. ``description`` says when
    the situation holds in words staff use ("a player who asked for help is beside the robot
    and their card shows bingo"); left out, the situation's name stands in.
    """

    name: str
    when: Callable[[ObsT], bool]
    label: StateLabel
    behavior: str
    target: Target[ObsT] = field(default=NO_TARGET)
    description: str = ""

    @property
    def said(self) -> str:
        """When the situation holds, in words: its description, else its name."""
        return self.description or self.name.replace("_", " ")

    @property
    def row(self) -> TableRow:
        """The Table I row: this situation's label and its expected behavior."""
        return TableRow(label=self.label, expected_behavior=self.behavior)

    def command(self, observation: ObsT) -> Command:
        """The instructed command in ``observation`` (which this situation must hold for)."""
        return Command(behavior=self.behavior, target=self.target(observation))


@dataclass(frozen=True, slots=True)
class Reading:
    """A quantity the instructed rules read, as staff see it: ``label`` and its ``value``.

    ``value`` is already in words ("7 of 15"); ``due`` is True when the quantity is what
    makes a situation hold now (15 of 15: a joke is due).
    """

    label: str
    value: str
    due: bool = False


@dataclass(frozen=True, slots=True)
class Quantity(Generic[ObsContra]):
    """A quantity an instructed rule depends on, read from the observation.

    ``read`` gives the value in words; ``due``, if given, says whether the value makes its
    situation hold. Bingo lists the numbers called since the last joke ("7 of 15"), Trivia
    the time left to answer.
    """

    label: str
    read: Callable[[ObsContra], str]
    due: Callable[[ObsContra], bool] | None = None

    def reading(self, observation: ObsContra) -> Reading:
        """The quantity's value in ``observation``."""
        due = self.due is not None and self.due(observation)
        return Reading(self.label, self.read(observation), due)


class SituationTable(Generic[ObsT]):
    """An activity's situations in priority order; the first that holds decides.

    Checked when built: names are unique, no two situations share a label (Table I would
    give one situation two rows), and ``display_order``, if given, names every situation
    exactly once. ``quantities`` are what the situations' predicates count or measure, for
    staff to see while they teach.
    """

    def __init__(
        self,
        situations: Sequence[Situation[ObsT]],
        *,
        display_order: Sequence[str] = (),
        quantities: Sequence[Quantity[ObsT]] = (),
    ) -> None:
        """Hold ``situations``, matched in the order given; rows print in ``display_order``."""
        self.situations: tuple[Situation[ObsT], ...] = tuple(situations)
        self.quantities: tuple[Quantity[ObsT], ...] = tuple(quantities)
        if not self.situations:
            raise FacilitatorError("a situation table needs at least one situation")
        names = [s.name for s in self.situations]
        _refuse_repeats("situation names", names)
        _refuse_repeats("labels", [_label_text(s.label) for s in self.situations])
        order = tuple(display_order) or tuple(names)
        if sorted(order) != sorted(names):
            missing = sorted(set(names) - set(order))
            unknown = sorted(set(order) - set(names))
            raise FacilitatorError(
                "display_order must name every situation once; "
                f"missing: {', '.join(missing) or 'none'}, unknown: {', '.join(unknown) or 'none'}"
            )
        by_name = {s.name: s for s in self.situations}
        self.display_order: tuple[str, ...] = order
        self._rows = tuple(by_name[n].row for n in order)

    def situation(self, observation: ObsT) -> Situation[ObsT]:
        """The first situation that holds in ``observation``.

        Raises :class:`FacilitatorError` when none does: a table should end with a situation
        that always holds, so that every observation has a row.
        """
        for situation in self.situations:
            if situation.when(observation):
                return situation
        raise FacilitatorError(
            f"no situation of the table holds at step {observation.k}; end the table with "
            "one that always holds"
        )

    def instructed(self, observation: ObsT) -> Command:
        """The command an instructed person gives in ``observation``."""
        return self.situation(observation).command(observation)

    def label(self, observation: ObsT) -> StateLabel:
        """The Table I label of ``observation``."""
        return self.situation(observation).label

    def table_rows(self) -> tuple[TableRow, ...]:
        """Every row of Table I, in display order."""
        return self._rows

    def in_display_order(self) -> tuple[Situation[ObsT], ...]:
        """The situations in the order a game meets them (the order the rows print in)."""
        by_name = {s.name: s for s in self.situations}
        return tuple(by_name[n] for n in self.display_order)

    def readings(self, observation: ObsT) -> tuple[Reading, ...]:
        """The value of every quantity the situations read, in ``observation``."""
        return tuple(q.reading(observation) for q in self.quantities)

    def replacing(
        self,
        name: str,
        *,
        when: Callable[[ObsT], bool] | None = None,
        description: str | None = None,
        quantities: Sequence[Quantity[ObsT]] | None = None,
    ) -> "SituationTable[ObsT]":
        """This table with situation ``name`` holding ``when`` (and said as ``description``).

        A teacher's own style is the instructed rules with one situation changed: jokes at
        another rhythm are the joke situation with another predicate. The display order stays;
        the quantities stay unless ``quantities`` is given.
        """
        if name not in {s.name for s in self.situations}:
            raise FacilitatorError(f"the table has no situation {name!r}")
        situations = [
            replace(
                s,
                when=s.when if when is None else when,
                description=s.description if description is None else description,
            )
            if s.name == name
            else s
            for s in self.situations
        ]
        return SituationTable(
            situations,
            display_order=self.display_order,
            quantities=self.quantities if quantities is None else quantities,
        )

    def never_held(self, observations: Iterable[ObsT]) -> tuple[Situation[ObsT], ...]:
        """The situations that decided none of ``observations``, in table order.

        A situation listed here after a coverage game is a row the simulator never stages,
        or one that an earlier situation always shadows.
        """
        seen = {self.situation(o).name for o in observations}
        return tuple(s for s in self.situations if s.name not in seen)


def always(observation: Observation) -> bool:
    """A predicate that always holds: for a table's last, default situation."""
    return True


def _label_text(label: StateLabel) -> str:
    return f"({label.activity_state}, {label.assistance_request}, {label.user_activity_state})"


def _refuse_repeats(what: str, values: Sequence[str]) -> None:
    repeated = sorted({v for v in values if values.count(v) > 1})
    if repeated:
        raise FacilitatorError(f"a situation table repeats {what}: {', '.join(repeated)}")
