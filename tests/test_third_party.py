"""A third party's activity beside Bingo and Trivia, installed through its entry point.

The sing-along of the plugin guide (``examples/singalong.py``) is laid out as pip installs a
distribution (the module, and a ``.dist-info`` folder naming it under the ``facilitator``
entry-point group) in a folder of its own, which the commands below find on ``PYTHONPATH``.
Every command then runs in a process of its own, as staff run them: the core's commands and
the teaching app work on the sing-along with Bingo and Trivia blocked, all three are listed
together, and ``FACILITATOR_BLOCK_PLUGINS`` hides any one of them.

The guide's code is the example module itself, and what the guide says it prints is what it
prints, so the guide cannot drift from the code.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "singalong.py"
GUIDE = ROOT / "docs" / "plugins.md"
ACTIVITIES = ("bingo", "singalong", "trivia")


@pytest.fixture
def site(singalong_site: Path) -> Path:
    """The sing-along laid out as an installed distribution (see conftest)."""
    return singalong_site


def command(
    site: Path, *args: str, block: str = "", cwd: Path | None = None, timeout: float = 120
) -> subprocess.CompletedProcess[str]:
    """``facilitator ARGS`` in a new process that finds the sing-along, ``block`` hidden."""
    env = {**os.environ, "PYTHONPATH": str(site), "FACILITATOR_BLOCK_PLUGINS": block}
    return subprocess.run(
        [sys.executable, "-m", "facilitator.cli.main", *args],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def listed(site: Path, block: str = "") -> set[str]:
    result = command(site, "activities", "--json", block=block)
    assert result.returncode == 0, result.stderr
    return {activity["name"] for activity in json.loads(result.stdout)}


def test_the_guide_shows_the_example_module_and_what_it_prints() -> None:
    guide = GUIDE.read_text()
    code = EXAMPLE.read_text()
    assert f"```python\n{code}```" in guide
    printed = subprocess.run(
        [sys.executable, str(EXAMPLE)], capture_output=True, text=True, timeout=300, check=True
    ).stdout
    assert "286 steps, 100% as instructed" in printed
    assert f"prints\n\n```text\n{printed}```" in guide


def test_the_three_activities_are_listed_together_and_each_can_be_hidden(site: Path) -> None:
    assert listed(site) == set(ACTIVITIES)
    for hidden in ACTIVITIES:
        assert listed(site, block=hidden) == set(ACTIVITIES) - {hidden}


def test_every_command_runs_the_sing_along_with_bingo_and_trivia_blocked(
    site: Path, tmp_path: Path
) -> None:
    block = "bingo,trivia"
    behaviors = command(site, "behaviors", "singalong", "--json", block=block)
    assert behaviors.returncode == 0, behaviors.stderr
    names = [b["name"] for b in json.loads(behaviors.stdout)]
    assert names == ["welcome", "sing_verse", "go_to", "cheer_up", "go_back", "goodbye"]

    demo = tmp_path / "demo.jsonl"
    made = command(site, "demo", "singalong", "--scripted", "--coverage", "-o", str(demo),
                   "--players", "3", block=block)  # fmt: skip
    assert made.returncode == 0, made.stderr
    policy = tmp_path / "policy.json"
    learned = command(site, "learn", str(demo), "-o", str(policy), block=block)
    assert learned.returncode == 0, learned.stderr
    rules = command(site, "rules", str(policy), block=block)
    assert rules.returncode == 0 and "Cheer up" in rules.stdout, rules.stderr

    results = tmp_path / "facilitate.json"
    led = command(site, "facilitate", "singalong", "--policy", str(policy), "--games", "5",
                  "--json", str(results), block=block)  # fmt: skip
    assert led.returncode == 0, led.stderr
    assert json.loads(results.read_text())["success_rate"] == 1.0

    for scenario in ("1", "2", "3"):
        out = tmp_path / f"scenario{scenario}.json"
        ran = command(site, "experiment", "singalong", "--scenario", scenario, "--games", "3",
                      "--json", str(out), block=block)  # fmt: skip
        assert ran.returncode == 0, ran.stderr
        assert out.stat().st_size > 0

    hidden = command(site, "behaviors", "bingo", block=block)
    assert hidden.returncode == 2 and "bingo" in hidden.stderr
    assert len(hidden.stderr.strip().splitlines()) == 1


APP_SCRIPT = """
import asyncio, sys
from pathlib import Path

from facilitator.tui.app import TeachingApp
from facilitator.tui.scripted import play_game
from facilitator.tui.session import StartOptions
from facilitator.tui.screens.dialogs import ConfirmDialog

async def main():
    options = StartOptions(seed=0, players=3, coverage=True, guided=False)
    app = TeachingApp("singalong", data_root=Path(sys.argv[1]), options=options)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        played = await play_game(pilot, accept=False, wait_for_learning=False)
        assert isinstance(app.screen, ConfirmDialog), app.screen
        await pilot.press("y")
        print("commands", played.commands, "saved", app.session.demonstration.finished)

asyncio.run(main())
"""


def test_the_teaching_app_demonstrates_the_sing_along_with_bingo_and_trivia_blocked(
    site: Path, tmp_path: Path
) -> None:
    env = {**os.environ, "PYTHONPATH": str(site), "FACILITATOR_BLOCK_PLUGINS": "bingo,trivia"}
    result = subprocess.run(
        [sys.executable, "-c", APP_SCRIPT, str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "saved True" in result.stdout
    saved = list((tmp_path / "singalong").rglob("*.jsonl"))
    assert len(saved) == 1
