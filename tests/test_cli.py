"""The command line as a user runs it: real subprocesses, exit codes, one-line errors.

The commands run on the sing-along of the plugin guide, installed as a third party's
distribution beside whatever else is installed, so they need no activity plugin.
"""

import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "facilitator.cli.main"]

Run = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture(scope="module")
def run(singalong_env: dict[str, str]) -> Run:
    """``run(*args)``: ``facilitator ARGS`` in a new process that finds the sing-along."""

    def facilitator(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [*CLI, *args], env=singalong_env, capture_output=True, text=True, timeout=300
        )

    return facilitator


def fails_cleanly(result: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


@pytest.fixture(scope="module")
def recorded(run: Run, tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("cli")
    demo = folder / "coverage.jsonl"
    made = run("demo", "singalong", "--scripted", "--coverage", "--seed", "2", "-o", str(demo))
    assert made.returncode == 0, made.stderr
    policy = folder / "policy.json"
    result = run("learn", str(demo), "-o", str(policy))
    assert result.returncode == 0, result.stderr
    assert "learned" in result.stdout
    return demo, policy


def test_help_does_not_load_heavy_libraries() -> None:
    code = (
        "import sys, runpy\n"
        "sys.argv = ['facilitator', '--help']\n"
        "try:\n    runpy.run_module('facilitator.cli.main', run_name='__main__')\n"
        "except SystemExit:\n    pass\n"
        "heavy = [m for m in ('sklearn', 'cv2', 'pocketsphinx', 'textual') if m in sys.modules]\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout
    assert "experiment" in out.stdout and "facilitate" in out.stdout


def test_activities_and_behaviors_list_what_is_installed(run: Run, singalong) -> None:
    listed = json.loads(run("activities", "--json").stdout)
    names = [activity["name"] for activity in listed]
    assert "singalong" in names and names == sorted(names)
    mine = listed[names.index("singalong")]
    assert {"title": "Sing-along", "version": "0.1.0"}.items() <= mine.items()
    behaviors = json.loads(run("behaviors", "singalong", "--json").stdout)
    assert [b["name"] for b in behaviors] == [b.name for b in singalong.repertoire().behaviors]
    go_to = next(b for b in behaviors if b["name"] == "go_to")
    assert go_to["target"] == "user" and "go to" in go_to["phrases"]
    assert '"cheer up …player"' in run("behaviors", "singalong").stdout


def test_scenario_3_json_has_the_rows_of_table_one(run: Run, singalong, tmp_path: Path) -> None:
    out = tmp_path / "s3.json"
    result = run("experiment", "singalong", "--scenario", "3", "--games", "5", "--json", str(out))
    assert result.returncode == 0, result.stderr
    assert "Table I" in result.stdout
    rows = json.loads(out.read_text())["rows"]
    assert len(rows) == len(singalong.table_rows()) == 6
    keys = {
        "activity_state",
        "assistance_request",
        "user_activity_state",
        "expected_behavior",
        "success_rate",
        "instances",
    }
    assert all(keys <= row.keys() for row in rows)
    assert all(row["success_rate"] == 1.0 for row in rows)


def test_demo_learn_rules_facilitate(run: Run, recorded, tmp_path: Path) -> None:
    _, policy = recorded
    rules = run("rules", str(policy))
    assert rules.returncode == 0 and "Rule 1:" in rules.stdout and "Cheer up" in rules.stdout
    out = tmp_path / "rows.json"
    result = run(
        "facilitate",
        "singalong",
        "--policy",
        str(policy),
        "--games",
        "3",
        "--players",
        "6",
        "--json",
        str(out),
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(out.read_text())
    assert data["players"] == 6 and data["success_rate"] == 1.0 and len(data["rows"]) == 6


def test_bad_input_gets_one_line_and_exit_2(run: Run, recorded, tmp_path: Path) -> None:
    demo, policy = recorded
    fails_cleanly(run("behaviors", "chess"), "unknown activity 'chess'", "singalong")
    fails_cleanly(run("experiment", "singalong", "--scenario", "3", "--players", "0"), "--players")
    fails_cleanly(
        run("learn", str(tmp_path / "none.jsonl"), "-o", str(tmp_path / "p.json")), "none.jsonl"
    )
    broken = tmp_path / "broken.jsonl"
    lines = demo.read_text().splitlines()
    step = json.loads(lines[1])
    step["observation"]["k"] = "soon"
    broken.write_text("\n".join([lines[0], json.dumps(step), *lines[2:]]) + "\n")
    fails_cleanly(run("learn", str(broken), "-o", str(tmp_path / "p.json")), "broken.jsonl:2", "k")
    odd = tmp_path / "odd.jsonl"
    step = json.loads(lines[1])
    step["command"]["behavior"] = "dance"
    odd.write_text("\n".join([lines[0], json.dumps(step), *lines[2:]]) + "\n")
    fails_cleanly(run("learn", str(odd), "-o", str(tmp_path / "p.json")), "dance")
    assert not (tmp_path / "p.json").exists()
    other = tmp_path / "other.json"
    raw = json.loads(policy.read_text())
    raw["schema_digest"] = "ffffffffffffffff"
    other.write_text(json.dumps(raw))
    fails_cleanly(run("facilitate", "singalong", "--policy", str(other)), "other.json", "schema")
    raw["activity"] = "chess"
    other.write_text(json.dumps(raw))
    fails_cleanly(run("facilitate", "singalong", "--policy", str(other)), "for activity 'chess'")
    fails_cleanly(run("demo", "singalong", "-o", str(tmp_path / "x.jsonl")), "facilitator teach")
    fails_cleanly(run("demo", "singalong", "--scripted", "-o", str(demo)), "already exists")
    fails_cleanly(run("learn", str(demo), "-o", str(policy)), "already exists", "--force")


def test_cut_short_trajectory_still_teaches(run: Run, recorded, tmp_path: Path) -> None:
    demo, _ = recorded
    cut = tmp_path / "cut.jsonl"
    data = demo.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    result = run("learn", str(cut), "-o", str(tmp_path / "p.json"))
    assert result.returncode == 0, result.stderr
    assert "cut short" in result.stderr
