"""Trivia's panel in the teaching app, driven through Textual's Pilot.

A coverage game of Trivia is demonstrated by keys: the panel shows the question with its
options, each team's card as the robot reads it and the scores, and, once the answer is out,
the right option marked.
"""

import asyncio
from pathlib import Path

from facilitator.tui.app import TeachingApp
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.scripted import give
from facilitator.tui.session import StartOptions
from facilitator_trivia import behaviors as b
from facilitator_trivia.panel import TriviaPanel


def panel_text(app: TeachingApp) -> str:
    panel = app.screen.query_one(TriviaPanel)
    return "\n".join(str(static.render()) for static in panel.query("Static"))


def test_the_panel_shows_the_question_the_cards_and_the_scores(tmp_path: Path) -> None:
    async def scenario():  # Pilot's session types are optional until a game starts
        options = StartOptions(seed=3, coverage=True, guided=False)
        app = TeachingApp("trivia", data_root=tmp_path, options=options)
        async with app.run_test(size=(120, 40)) as pilot:
            await pilot.press("enter")
            assert isinstance(app.screen, DemonstrateScreen)
            await pilot.pause()
            text = panel_text(app)
            assert "No question asked yet" in text and "1 Roses" in text and "waiting" in text
            session = app.session
            seen_cards = seen_reveal = False
            for _ in range(80):  # a round and a half of a coverage game
                observation = session.demonstration.observation
                command = session.activity.instructed(observation)
                await give(pilot, command, accept=False)
                await pilot.pause()
                text = panel_text(app)
                observation = session.demonstration.observation
                if observation.question_open:
                    assert observation.question in text and "time left" in text
                    seen_cards |= "card " in text
                if command.behavior == b.REVEAL_ANSWER:
                    assert f"✓ {observation.correct}" in text
                    seen_reveal = True
                if command.behavior == b.ANNOUNCE_SCORE:
                    assert " pts" in text
                    break
            assert seen_cards and seen_reveal

    asyncio.run(scenario())
