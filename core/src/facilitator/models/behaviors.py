"""The robot model: primitive behaviors b = f(θ gestures, speech, display image).

A behavior is what the robot already knows how to do; an activity is taught as the right
behavior for each activity state. Behaviors carry the phrases staff may say to ask for them,
so a speech grammar can be built from the repertoire of any installed activity.
"""

from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from facilitator.models.base import FrozenModel

#: What a behavior is aimed at: nobody, or one user (who to help, where to drive).
TargetKind = Literal["none", "user"]


class Keyframe(FrozenModel):
    """Joint positions θ (radians) the robot reaches at time ``t`` seconds into a gesture."""

    t: float = Field(ge=0)
    joints: dict[str, float]


class Gesture(FrozenModel):
    """A named motion: keyframes in time order, interpolated by the robot backend."""

    name: str
    keyframes: tuple[Keyframe, ...] = ()

    @field_validator("keyframes")
    @classmethod
    def _in_time_order(cls, keyframes: tuple[Keyframe, ...]) -> tuple[Keyframe, ...]:
        times = [frame.t for frame in keyframes]
        if times != sorted(times):
            raise ValueError(f"keyframe times must not go backwards, got {times}")
        return keyframes

    @classmethod
    def through(
        cls, name: str, *poses: dict[str, float], rest: dict[str, float], step: float = 0.6
    ) -> "Gesture":
        """A gesture that starts and ends at ``rest`` and passes through ``poses`` evenly in
        time, one every ``step`` seconds; joints a pose leaves out stay at rest."""
        frames = [rest, *poses, rest]
        return cls(
            name=name,
            keyframes=tuple(
                Keyframe(t=round(i * step, 2), joints={**rest, **pose})
                for i, pose in enumerate(frames)
            ),
        )


#: The gesture of a behavior that moves nothing.
STILL = Gesture(name="still")


class Display(FrozenModel):
    """What the robot's chest screen shows during a behavior: a caption and an optional image."""

    text: str
    image: str | None = None


class Behavior(FrozenModel):
    """A primitive robot behavior of an activity's repertoire.

    ``speech`` is a template: ``{target}`` is replaced by the target user's name and other
    ``{fields}`` by values the simulator supplies when the behavior is performed (for example
    the number being called).

    Left out, ``title`` is the name in words (``sing_verse`` → "Sing verse"), the chest screen
    shows the title, and the gesture is :data:`STILL`, so a first repertoire needs only names,
    phrases and speech.

    ``title`` is the paper's term, for tables that reproduce the paper; ``label`` is the few
    words staff use for the behavior everywhere else ("Go to", "Say goodbye"): left out, the
    first phrase, so what staff read is what they say or type.
    """

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    # The empty defaults are filled in from the name before validation.
    title: str = ""
    phrases: tuple[str, ...] = Field(min_length=1)
    speech: str
    gesture: Gesture = STILL
    display: Display = Display(text="")
    target: TargetKind = "none"
    description: str = ""
    label: str = ""

    @model_validator(mode="before")
    @classmethod
    def _default_title_label_and_display(cls, data: Any) -> Any:
        if not isinstance(data, dict) or not isinstance(data.get("name"), str):
            return data
        title = data.get("title") or data["name"].replace("_", " ").capitalize()
        phrases = data.get("phrases")
        first = phrases[0] if isinstance(phrases, list | tuple) and phrases else ""
        said = first[:1].upper() + first[1:] if isinstance(first, str) else ""
        label = data.get("label") or said or title
        return {"display": Display(text=title), **data, "title": title, "label": label}

    @field_validator("phrases")
    @classmethod
    def _phrases_are_words(cls, phrases: tuple[str, ...]) -> tuple[str, ...]:
        for phrase in phrases:
            if not phrase.strip() or phrase != phrase.lower().strip():
                raise ValueError(f"phrase {phrase!r} must be lower-case words without padding")
        return phrases


class Repertoire(FrozenModel):
    """The behaviors an activity can use, in the order staff see them."""

    behaviors: tuple[Behavior, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique(self) -> "Repertoire":
        names = [b.name for b in self.behaviors]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"behavior names must be unique, repeated: {', '.join(dupes)}")
        phrases = [p for b in self.behaviors for p in b.phrases]
        clash = sorted({p for p in phrases if phrases.count(p) > 1})
        if clash:
            raise ValueError(f"a phrase may name one behavior only, repeated: {', '.join(clash)}")
        return self

    @property
    def names(self) -> tuple[str, ...]:
        """Behavior names in repertoire order."""
        return tuple(b.name for b in self.behaviors)

    @property
    def labels(self) -> dict[str, str]:
        """Each behavior's staff label by name: the words rules and screens use for it."""
        return {b.name: b.label for b in self.behaviors}

    def get(self, name: str) -> Behavior:
        """The behavior called ``name``; ``KeyError`` naming the known ones otherwise."""
        for behavior in self.behaviors:
            if behavior.name == name:
                return behavior
        raise KeyError(f"unknown behavior {name!r}; known: {', '.join(self.names)}")
