"""Snapshots of every screen of the teaching app at 80×24 and 120×40.

Each screen is reached by keys from a fixed game (seed 3, coverage) and fixed demonstrations,
so the pictures only change when the app's look does. Run ``pytest --snapshot-update`` after
an intended change and look at the new SVGs before committing them.
"""

from datetime import UTC, datetime

import pytest

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.learning import learn
from facilitator.plugins import default_host
from facilitator.recording import save_trajectory
from facilitator.tui.app import TeachingApp
from facilitator.tui.session import StartOptions

SIZES = [pytest.param((80, 24), id="80x24"), pytest.param((120, 40), id="120x40")]
CREATED = datetime(2026, 5, 4, 10, 30, tzinfo=UTC)


def app_for(data, **options) -> TeachingApp:
    values = {"seed": 3, "coverage": True, "guided": False, "demonstrator": "Ann", **options}
    return TeachingApp("bingo", data_root=data, options=StartOptions(**values))


def recorded(data, *, learn_policy: bool) -> None:
    """Two demonstrations (one unfinished one would be offered for resuming, so none here)."""
    bingo = default_host().activity("bingo")
    folder = data / "bingo"
    trajectories = []
    for name, seed, coverage in (("coverage-game", 11, True), ("random-game", 12, False)):
        t = demonstrate(
            bingo, ScriptedDemonstrator(bingo, name="Ann"), seed=seed, players=4, coverage=coverage
        )
        t = t.model_copy(update={"header": t.header.model_copy(update={"created": CREATED})})
        save_trajectory(folder / f"{name}.jsonl", t)
        trajectories.append(t)
    if learn_policy:
        learn(trajectories[:1], bingo).save(folder / "policy.json")


async def settle(pilot) -> None:
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def demonstrated(pilot) -> None:
    """Start the game and give its first commands, one of them aimed at a player."""
    app = pilot.app
    await pilot.press("enter")
    for _ in range(7):
        command = app.session.activity.instructed(app.session.demonstration.observation)
        keys = [app.session.keys[command.behavior]]
        if command.target is not None:
            keys.append(str(app.session.demonstration.observation.user(command.target).seat + 1))
        await pilot.press(*keys)
        await settle(pilot)


@pytest.mark.parametrize("size", SIZES)
def test_picker(snap_compare, tmp_path, size):
    app = TeachingApp(None, data_root=tmp_path, options=StartOptions(seed=3))
    assert snap_compare(app, terminal_size=size)


@pytest.mark.parametrize("size", SIZES)
def test_setup(snap_compare, tmp_path, size):
    assert snap_compare(app_for(tmp_path), terminal_size=size)


@pytest.mark.parametrize("size", SIZES)
def test_demonstrate(snap_compare, tmp_path, size):
    recorded(tmp_path, learn_policy=False)
    assert snap_compare(app_for(tmp_path, guided=True), terminal_size=size, run_before=demonstrated)


@pytest.mark.parametrize("size", SIZES)
def test_help(snap_compare, tmp_path, size):
    async def run_before(pilot):
        await demonstrated(pilot)
        await pilot.press("f1")

    assert snap_compare(app_for(tmp_path), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_teach(snap_compare, tmp_path, size):
    recorded(tmp_path, learn_policy=False)

    async def run_before(pilot):
        await pilot.press("f3", "l")
        await settle(pilot)

    assert snap_compare(app_for(tmp_path), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_teach_table_one(snap_compare, tmp_path, size):
    recorded(tmp_path, learn_policy=True)

    async def run_before(pilot):
        await pilot.press("f3", "minus", "minus", "e")
        await settle(pilot)

    assert snap_compare(app_for(tmp_path), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_watch(snap_compare, tmp_path, size):
    recorded(tmp_path, learn_policy=True)

    async def run_before(pilot):
        await pilot.press("f4", *["s"] * 9)
        await settle(pilot)

    assert snap_compare(app_for(tmp_path), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_teach_coverage(snap_compare, tmp_path, size):
    recorded(tmp_path, learn_policy=False)

    async def run_before(pilot):
        # Only the short random game: some situations are not covered yet.
        await pilot.press("f3", "space", "2")
        await settle(pilot)

    assert snap_compare(app_for(tmp_path), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_resume_offer(snap_compare, tmp_path, size):
    bingo = default_host().activity("bingo")
    game = demonstrate(
        bingo, ScriptedDemonstrator(bingo, name="Ann"), seed=11, players=4, coverage=True
    )
    header = game.header.model_copy(update={"created": CREATED})
    unfinished = game.model_copy(
        update={"header": header, "steps": game.steps[:7], "complete": False}
    )
    save_trajectory(tmp_path / "bingo" / "unfinished.jsonl", unfinished)
    assert snap_compare(app_for(tmp_path), terminal_size=size)
