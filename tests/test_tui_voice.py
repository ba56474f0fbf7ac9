"""Spoken commands through the app's voice path: real espeak-ng speech, real PocketSphinx.

WAV files are spoken by the bundled espeak-ng (``python -m facilitator.espeak``, its default
voice) into the test's folder and given to the app as its voice input (as ``facilitator teach
--wav`` does). Space listens in a worker thread; the command heard is shown for confirmation
and reaches the game only after a yes, typed or spoken. Speech that is not a command is
reported and changes nothing.
"""

import asyncio
import subprocess
import sys
from pathlib import Path

from facilitator.models import Command
from facilitator.tui.app import TeachingApp
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.screens.dialogs import ConfirmDialog
from facilitator.tui.session import StartOptions
from facilitator.tui.voice import VoiceInput


def speak(folder: Path, name: str, text: str) -> Path:
    """``text`` spoken by espeak-ng into ``folder/name.wav``."""
    path = folder / f"{name}.wav"
    command = [sys.executable, "-m", "facilitator.espeak", "-s", "150", "-w", str(path)]
    subprocess.run([*command, "--", text], check=True, timeout=30)
    return path


async def heard(pilot) -> None:
    """Wait until the voice worker has heard its utterance and the screen has acted on it."""
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


def test_spoken_commands_are_confirmed_before_they_are_sent(tmp_path):
    wavs = [
        speak(tmp_path, "greeting", "greeting"),
        speak(tmp_path, "go", "go to Ruth"),
        speak(tmp_path, "yes", "yes"),
        speak(tmp_path, "chatter", "what a lovely day it is today"),
        speak(tmp_path, "joke", "tell a joke"),
        speak(tmp_path, "undo", "undo"),
        speak(tmp_path, "undo-again", "undo"),
    ]

    voice = VoiceInput(wavs)

    async def scenario():
        app = TeachingApp(
            "bingo",
            data_root=tmp_path / "data",
            voice=voice,
            options=StartOptions(seed=3, coverage=True, guided=False),
        )
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.press("enter")
            screen = app.screen
            assert isinstance(screen, DemonstrateScreen)
            demo = app.session.demonstration

            # "greeting": the indicator shows while the robot listens (the voice input is held
            # busy until it has been checked), then the command waits for confirmation while
            # nothing is sent; y sends it.
            indicator = screen.query_one("#voice")
            assert not indicator.has_class("-listening")
            with voice._lock:
                await pilot.press("space")
                assert indicator.has_class("-listening") and indicator.display
                assert "listening" in str(indicator.render())
            await heard(pilot)
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog), str(screen.query_one("#proposal").render())
            assert "“greeting”" in str(dialog.question) and "Greeting" in str(dialog.question)
            assert demo.steps == ()
            await pilot.press("y")
            assert [s.command for s in demo.steps] == [Command(behavior="greeting")]
            assert not indicator.has_class("-listening") and not indicator.display

            # "go to Ruth", then the answer spoken too: "yes".
            await pilot.press("space")
            await heard(pilot)
            assert isinstance(app.screen, ConfirmDialog)
            # Nobody asked for help, so the question also says what the rules would do.
            assert "Go to Ruth" in str(app.screen.question)
            assert "the room does not show now" in str(app.screen.question)
            await pilot.press("space")  # answer by voice
            await heard(pilot)
            assert demo.steps[-1].command == Command(behavior="navigate_to_user", target="p3")
            assert len(demo.steps) == 2

            # Chatter is not a command: one line says so, and nothing happens.
            await pilot.press("space")
            await heard(pilot)
            assert isinstance(app.screen, DemonstrateScreen)
            assert "Not understood" in str(screen.query_one("#proposal").render())
            assert len(demo.steps) == 2

            # A command refused with n is dropped.
            await pilot.press("space")
            await heard(pilot)
            assert isinstance(app.screen, ConfirmDialog)
            assert "Tell a joke" in str(app.screen.question)
            await pilot.press("n")
            assert len(demo.steps) == 2
            assert "Dropped" in str(screen.query_one("#proposal").render())

            # A spoken "undo" is asked as a command is: n keeps the step, y takes it back.
            for answer, steps in (("n", 2), ("y", 1)):
                await pilot.press("space")
                await heard(pilot)
                assert isinstance(app.screen, ConfirmDialog)
                assert "Undo the last step" in str(app.screen.question)
                assert len(demo.steps) == 2
                await pilot.press(answer)
                assert len(demo.steps) == steps
            assert "Not done: Undo the last step" in app.session.messages.messages[-2].text
            assert app.session.messages.messages[-1].text.startswith("↶ undone: step 2")
            assert "Not done" not in str(screen.query_one("#proposal").render())

            # No recording left: one line, and the keys keep working.
            await pilot.press("space")
            await heard(pilot)
            assert "no recording left" in str(screen.query_one("#proposal").render())
            await pilot.press("f")
            assert demo.steps[-1].command == Command(behavior="navigate_to_front")

    asyncio.run(scenario())


def test_no_microphone_is_one_line_and_the_keys_still_work(tmp_path):
    # An input device that does not exist stands for a machine without a microphone.
    voice = VoiceInput(device="no such microphone")

    async def scenario():
        app = TeachingApp(
            "bingo", data_root=tmp_path, voice=voice, options=StartOptions(seed=3, guided=False)
        )
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.press("enter", "space")
            await heard(pilot)
            message = str(app.screen.query_one("#proposal").render())
            assert message.startswith("No microphone") and "\n" not in message
            # In staff words on screen; why, in full, in the message history.
            assert "use the keys" in message and "device" not in message
            assert any("microphone: no microphone" in m.text for m in app.messages.messages)
            assert not app.screen.query_one("#voice").has_class("-listening")
            await pilot.press("g")
            assert app.session.demonstration.steps[-1].command == Command(behavior="greeting")

    asyncio.run(scenario())
