"""The activity picker, shown when ``facilitator teach`` is run without an activity."""

from typing import ClassVar

from textual.app import ComposeResult
from textual.content import Content
from textual.screen import Screen
from textual.widgets import Footer, Header, OptionList, Static
from textual.widgets.option_list import Option

from facilitator.activity import Activity


class PickerScreen(Screen[None]):
    """Choose which installed activity to teach."""

    AUTO_FOCUS = "OptionList"
    #: The list's keys, for the help.
    HELP_KEYS: ClassVar[list[tuple[str, str]]] = [
        ("↑ ↓", "choose an activity"),
        ("Enter", "open it"),
    ]

    def __init__(self, activities: dict[str, Activity]) -> None:
        super().__init__()
        self.activities = activities

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static("Which activity do you want to teach the robot?", id="intro")
        options = [
            Option(
                # Italic, not a muted colour: the highlighted option's background is a strong
                # blue on which muted grey cannot be read.
                Content.assemble((a.title, "bold"), "\n", (a.summary, "italic")),
                id=name,
            )
            for name, a in self.activities.items()
        ]
        yield OptionList(*options, id="activities")
        yield Static(
            Content.assemble(
                ("↑↓", "bold reverse"),
                " choose   ",
                ("Enter", "bold reverse"),
                " open   ",
                ("F1", "bold reverse"),
                " help",
            ),
            id="hint",
        )
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = "facilitator"
        self.sub_title = "choose an activity"

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        assert event.option.id is not None
        self.app.open_activity(event.option.id)  # type: ignore[attr-defined]
