"""Activity options on the command line: Trivia's ``--questions FILE`` on every command that
sets up games, refused with another activity, and a plugin's clashing option reported as its
plugin's failure without stopping the others."""

from pathlib import Path

import pytest

from facilitator.cli.main import main
from facilitator.errors import FacilitatorError
from facilitator.hookspecs import hookimpl
from facilitator.options import ActivityOption
from facilitator.plugins import PluginHost
from facilitator.recording import load_trajectory
from facilitator_trivia.activity import TriviaActivity

OURS = """question,a,b,c,d,answer,hint,fact
What colour is the sky on a clear day?,Green,Blue,Red,Yellow,B,Look up,Sunlight scatters.
How many legs has a spider?,Six,Eight,Ten,Four,B,More than an insect,Spiders are not insects.
"""


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, list[str], list[str]]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out.splitlines(), err.splitlines()


@pytest.fixture
def fresh_host(monkeypatch: pytest.MonkeyPatch) -> None:
    """A process-wide host of its own, so an activity configured here stays here."""
    monkeypatch.setattr("facilitator.plugins._default_host", None)


@pytest.fixture
def bank(tmp_path: Path) -> Path:
    path = tmp_path / "ours.csv"
    path.write_text(OURS)
    return path


def asked(path: Path) -> set[str]:
    """The questions the robot asked in a recorded game."""
    steps = load_trajectory(path).steps
    return {getattr(s.observation, "question", "") for s in steps} - {""}


def test_demo_asks_the_questions_staff_give(
    trivia, fresh_host, bank: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    game = tmp_path / "quiz.jsonl"
    code, _, err = run(capsys, "demo", "trivia", "--scripted", "--questions", str(bank),
                       "-o", str(game))  # fmt: skip
    assert code == 0, err
    assert asked(game) == {"What colour is the sky on a clear day?", "How many legs has a spider?"}
    # Without the option, the shipped bank (which has neither question) is asked.
    shipped = tmp_path / "shipped.jsonl"
    assert run(capsys, "demo", "trivia", "--scripted", "-o", str(shipped))[0] == 0
    assert asked(shipped) and not asked(shipped) & asked(game)


def test_facilitate_and_experiment_take_the_option_too(
    trivia, fresh_host, bank: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    game = tmp_path / "quiz.jsonl"
    assert run(capsys, "demo", "trivia", "--scripted", "--coverage", "-o", str(game))[0] == 0
    policy = tmp_path / "policy.json"
    assert run(capsys, "learn", str(game), "-o", str(policy))[0] == 0
    code, _, err = run(capsys, "facilitate", "trivia", "--policy", str(policy), "--games", "2",
                       "--questions", str(bank))  # fmt: skip
    assert code == 0, err
    code, _, err = run(capsys, "experiment", "trivia", "--scenario", "3", "--games", "2",
                       "--questions", str(bank))  # fmt: skip
    assert code == 0, err


def test_a_bad_bank_is_one_line_naming_its_row(
    trivia, fresh_host, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text(OURS.replace(",B,Look up", ",E,Look up"))
    code, out, err = run(capsys, "demo", "trivia", "--scripted", "--questions", str(bad),
                         "-o", str(tmp_path / "x.jsonl"))  # fmt: skip
    # One line for the file, then one per bad row, as 'facilitator trivia-questions' gives.
    assert (code, out) == (2, [])
    assert err == [
        "facilitator: error: 1 problem in the question file:",
        f"{bad}: row 2: field 'answer' is 'E'; write the letter of the right option: A, B, C or D",
    ]
    assert not (tmp_path / "x.jsonl").exists()


def test_another_activitys_option_is_refused(
    bingo, trivia, fresh_host, bank: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run(capsys, "demo", "bingo", "--scripted", "--questions", str(bank),
                         "-o", str(tmp_path / "x.jsonl"))  # fmt: skip
    assert (code, out) == (2, [])
    assert err == [
        "facilitator: error: --questions is an option of activity 'trivia', not of 'bingo' "
        "(its own options: none); leave it out"
    ]


def test_teach_without_an_activity_asks_for_the_one_the_option_belongs_to(
    trivia, fresh_host, bank: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(capsys, "teach", "--questions", str(bank))
    assert code == 2 and len(err) == 1
    assert "name the activity too: facilitator teach trivia --questions" in err[0]


def test_with_options_checks_the_bank_at_once(trivia, bank: Path) -> None:
    configured = TriviaActivity().with_options({"questions": str(bank)})
    observation = configured.simulator().reset(seed=0, players=2)
    assert observation.rounds == 2
    with pytest.raises(FacilitatorError, match="no option 'color'"):
        TriviaActivity().with_options({"color": "red"})


def test_an_activity_without_options_refuses_values(singalong) -> None:
    with pytest.raises(FacilitatorError, match="takes no options, got questions"):
        singalong.with_options({"questions": "x.csv"})
    assert singalong.with_options({}) is singalong


class _Seedy(TriviaActivity):
    """Claims ``--seed``, which the commands have themselves."""

    name = "seedy"

    def options(self) -> tuple[ActivityOption, ...]:
        return (ActivityOption(name="seed", help="a seed of its own"),)


def test_an_option_clashing_with_a_command_fails_its_plugin_only(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    class Plugin:
        @hookimpl
        def facilitator_register_activities(self, register) -> None:
            register(TriviaActivity())
            register(_Seedy())

    host = PluginHost(load_entry_points=False)
    host.register(Plugin())
    monkeypatch.setattr("facilitator.plugins._default_host", host)
    code, out, err = run(capsys, "demo", "seedy", "--scripted", "-o", str(tmp_path / "x.jsonl"))
    assert (code, out) == (2, [])
    assert err == [
        "facilitator: error: activity 'seedy' cannot set up games: its option --seed is already "
        "an option of the demo command itself; its plugin must give the option a name of its own"
    ]
    code, _, err = run(capsys, "demo", "trivia", "--scripted", "-o", str(tmp_path / "y.jsonl"))
    assert code == 0, err


LOADED = """
import sys
from facilitator.cli.main import build_parser
build_parser({argv!r})
print(",".join(m for m in ("pydantic", "numpy", "facilitator.activity") if m in sys.modules))
"""


@pytest.mark.parametrize(
    ("argv", "loaded"),
    [
        (["--help"], ""),
        (["rules", "policy.json"], ""),
        (["demo", "trivia"], "pydantic,numpy,facilitator.activity"),
    ],
)
def test_only_a_command_offering_activity_options_loads_the_activities(argv, loaded) -> None:
    """``facilitator --help`` and the other commands start without loading any data model;
    a command that offers the activities' options loads them to list those options."""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", LOADED.format(argv=argv)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == loaded
