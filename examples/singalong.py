"""A whole activity in one file: a sing-along the robot leads."""

from typing import ClassVar

import numpy as np

from facilitator import hookimpl
from facilitator.activity import Activity
from facilitator.features import Feature, StateExtractor
from facilitator.models import (
    Behavior,
    Command,
    Event,
    Observation,
    Point,
    Repertoire,
    RobotState,
    UserState,
    WorldState,
)
from facilitator.simulation import BaseSimulator
from facilitator.situations import AR, BESIDE, LONGEST_WAITING, Situation, SituationTable, label

REPERTOIRE = Repertoire(
    behaviors=(
        Behavior(name="welcome", phrases=("welcome everyone",), speech="Let's sing together."),
        Behavior(name="sing_verse", phrases=("next verse",), speech="La la la, verse {verse}."),
        Behavior(name="go_to", phrases=("go to",), speech="Coming, {target}.", target="user"),
        Behavior(name="cheer_up", phrases=("cheer up",), speech="Lovely, {target}!", target="user"),
        Behavior(name="go_back", phrases=("go back",), speech="Back to the front."),
        Behavior(name="goodbye", phrases=("say goodbye",), speech="Thank you for singing!"),
    )
)


class SingWorld(WorldState):
    verses: int
    sung: int = 0
    greeted: bool = False


class SingObservation(Observation):
    verses: int
    sung: int = 0
    greeted: bool = False


class SingSimulator(BaseSimulator[UserState, SingObservation]):
    """A song of 4-7 verses; after each verse a singer may press their button for help."""

    repertoire = REPERTOIRE
    observation_type = SingObservation

    def reset(self, *, seed, players, names=None, coverage=False) -> SingObservation:
        self.start()
        rng = np.random.default_rng(seed)  # every draw of the game is made here
        self.verses, self.sung, self.greeted = int(rng.integers(4, 8)), 0, False
        self.at: str | None = None  # the singer the robot is beside
        self.presses = rng.random((self.verses, players)) < 0.15
        self.presses[0, 0] |= coverage  # a coverage game meets every situation
        names = names or [f"Singer {i + 1}" for i in range(players)]
        where = [Point(x=2.0, y=i) for i in range(players)]
        self.singers = [
            UserState(id=f"p{i + 1}", name=n, seat=i, location=where[i], activity_state="singing")
            for i, n in enumerate(names)
        ]
        return self.observe()

    def users(self) -> list[UserState]:
        return self.singers

    def speech_fields(self, command, target) -> dict[str, str]:
        return {**super().speech_fields(command, target), "verse": str(self.sung + 1)}

    def perform(self, command: Command, target: UserState | None) -> list[Event]:
        events = []
        if command.behavior == "welcome":
            self.greeted = True
        elif command.behavior == "sing_verse" and self.sung < self.verses:
            for s, presses in zip(self.singers, self.presses[self.sung], strict=True):
                if presses and not s.assistance_request:
                    asks = {"assistance_request": True, "request_since": self.k}
                    self.singers[s.seat] = s.model_copy(update=asks)
                    events.append(Event(kind="player", user=s.id, text=f"{s.name} asks"))
            self.sung += 1
        elif command.behavior in ("go_to", "go_back"):
            self.at = target.id if target else None
        elif command.behavior == "cheer_up" and target and self.at == target.id:
            done = {"assistance_request": False, "request_since": None}
            self.singers[target.seat] = target.model_copy(update=done)
        elif command.behavior == "goodbye":
            self.done = True
        return events

    @property
    def world(self) -> SingWorld:
        return SingWorld(
            k=self.k, robot=RobotState(at_user=self.at), users=tuple(self.singers),
            done=self.done, verses=self.verses, sung=self.sung, greeted=self.greeted,
        )  # fmt: skip

    def sees(self, world: WorldState, user: UserState) -> bool:
        # The robot sees how a singer is doing only beside one who asked for help.
        return user.assistance_request and world.robot.at_user == user.id


def asked_beside(o: SingObservation) -> bool | None:
    return o.beside.assistance_request if o.beside else None  # None: not observed


def others_ask(o: SingObservation) -> bool:
    return any(u.assistance_request and u.id != o.robot.at_user for u in o.users)


class SingExtractor(StateExtractor[SingObservation]):
    user_states = ("singing",)
    activity_features = (
        Feature("greeted", "the robot has welcomed everyone", lambda o: o.greeted),
        Feature("at_front", "the robot is at the front", lambda o: o.beside is None),
        Feature("others_request", "a singer it is not beside asks", others_ask),
        Feature("beside_requests", "the singer beside the robot asks", asked_beside),
        Feature("song_over", "every verse has been sung", lambda o: o.sung >= o.verses),
    )


SITUATIONS = SituationTable[SingObservation](
    (
        Situation("start", lambda o: not o.greeted, label("Start"), "welcome"),
        Situation(
            "help",
            lambda o: bool(asked_beside(o)),
            label("Help", AR, "singing"),
            "cheer_up",
            BESIDE,
        ),
        Situation("back", lambda o: o.beside is not None, label("Navigate"), "go_back"),
        Situation(
            "go", lambda o: bool(o.requests), label("Navigate", AR), "go_to", LONGEST_WAITING
        ),
        Situation("end", lambda o: o.sung >= o.verses, label("End"), "goodbye"),
        Situation("sing", lambda o: True, label("Sing"), "sing_verse"),
    )
)


class SingAlong(Activity[SingObservation]):
    name: ClassVar[str] = "singalong"
    title: ClassVar[str] = "Sing-along"
    summary: ClassVar[str] = "The robot leads a song and cheers up singers who ask."
    observation_type: ClassVar[type[Observation]] = SingObservation
    default_players: ClassVar[int] = 3
    situations: ClassVar[SituationTable[SingObservation]] = SITUATIONS
    version = "0.1.0"

    def repertoire(self) -> Repertoire:
        return REPERTOIRE

    def simulator(self) -> SingSimulator:
        return SingSimulator()

    def extractor(self) -> SingExtractor:
        return SingExtractor()


@hookimpl
def facilitator_register_activities(register) -> None:
    """What the entry point's module holds: ``singalong = "singalong"``."""
    register(SingAlong())


if __name__ == "__main__":
    import sys

    from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
    from facilitator.experiments import facilitate
    from facilitator.learning import learn
    from facilitator.plugins import PluginHost
    from facilitator.testing import ActivityCheckError, check_activity

    host = PluginHost()
    host.register(sys.modules[__name__], name="singalong")  # as its entry point would
    activity = host.activity("singalong")
    check_activity(activity)  # raises ActivityCheckError listing every problem, if any

    teacher = ScriptedDemonstrator(activity, name="me")
    game = demonstrate(activity, teacher, seed=0, players=3, coverage=True)
    policy = learn([game], activity)
    print(policy.rules()[3])  # the rule for cheering up, aimed at a singer
    steps, rate, rows = facilitate(activity, policy, games=20, players=3)
    print(steps, "steps,", f"{rate:.0%} as instructed")

    class Forgetful(SingAlong):
        """Never says goodbye, so its games never end."""

        def instructed(self, observation: SingObservation) -> Command:
            command = super().instructed(observation)
            return Command(behavior="sing_verse") if command.behavior == "goodbye" else command

    try:
        check_activity(Forgetful(), max_steps=200)
    except ActivityCheckError as error:
        print(error)
