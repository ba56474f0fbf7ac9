"""Outside scripts run as a developer would run them, on the public API only.

``examples/own_demonstrator.py`` is run in a fresh interpreter from a temporary folder: it
records games of its own demonstrator, learns a policy and prints Table I. Its source is
parsed to check it uses no private name of facilitator and only names docs/api.md documents.
Every example script in docs/api.md runs too, and prints what the page says it prints
(numbers aside, so that a change to the simulator's draws does not fail the page).
"""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from facilitator.plugins import default_host
from facilitator.policy import Policy

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "examples" / "own_demonstrator.py"
API_DOC = ROOT / "docs" / "api.md"
RATE = re.compile(r"^success rate: (\d+\.\d)%$", re.MULTILINE)
EXAMPLE = re.compile(r"```python\n((?:(?!```).)*?)```\n\nprints\n\n```text\n(.*?)```", re.DOTALL)


def run_script(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """Run the example in ``folder`` with a fresh interpreter."""
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=300,
    )


def table_line(output: str, stage: str, request: str, user_state: str, title: str) -> str:
    """The printed Table I line of one situation; fails the test if it is missing."""
    for line in output.splitlines():
        words = line.split()
        if words[:3] == [stage, request, user_state] and title in line:
            return line
    raise AssertionError(f"no Table I line for {stage} {request} {user_state} {title!r}")


@pytest.fixture(scope="module")
def default_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """One run with the default options: 3 demonstrated games, 20 facilitated."""
    folder = tmp_path_factory.mktemp("outside")
    result = run_script(folder, "--out", "run")
    assert result.returncode == 0, result.stderr
    return folder, result.stdout


def test_records_the_demonstrations(default_run: tuple[Path, str]) -> None:
    folder, output = default_run
    files = sorted((folder / "run" / "demonstrations").glob("*.jsonl"))
    assert [f.name for f in files] == ["game-0.jsonl", "game-1.jsonl", "game-2.jsonl"]
    for path in files:
        assert f"recorded {Path('run') / 'demonstrations' / path.name} (" in output


def test_the_policy_file_validates(default_run: tuple[Path, str]) -> None:
    folder, _ = default_run
    activity = default_host().activity("bingo")
    policy = Policy.load(folder / "run" / "policy.json", activity)
    training = policy.document.training
    assert training.trajectories == 3
    assert training.demonstrators == ("coordinator",)
    assert {rule.label for rule in policy.document.rules} == set(activity.repertoire().names)


def test_prints_every_table_one_row_with_its_success_rate(default_run: tuple[Path, str]) -> None:
    _, output = default_run
    activity = default_host().activity("bingo")
    titles = {b.name: b.title for b in activity.repertoire().behaviors}
    for row in activity.table_rows():
        line = table_line(
            output,
            row.label.activity_state,
            row.label.assistance_request,
            row.label.user_activity_state,
            titles[row.expected_behavior],
        )
        rate, instances = line.split()[-2:]
        # The demonstrator keeps Table I's rules, so every situation is met and handled.
        assert rate == "100%", line
        assert int(instances) > 0, line
    assert "20 facilitated games" in output
    rates = RATE.findall(output)
    assert rates == ["100.0"]


def test_another_style_shows_in_table_one(tmp_path: Path) -> None:
    """Jokes every 10 numbers: learned faithfully, so Table I's Facilitate row drops."""
    result = run_script(tmp_path, "--out", "often", "--joke-every", "10", "--evaluate", "5")
    assert result.returncode == 0, result.stderr
    (rate,) = RATE.findall(result.stdout)
    assert float(rate) < 100.0
    line = table_line(result.stdout, "Facilitate", "ANR", "occluded", "Call Bingo number")
    assert line.split()[-2] != "100%"


def test_an_existing_recording_is_refused_in_one_line(default_run: tuple[Path, str]) -> None:
    folder, _ = default_run
    before = (folder / "run" / "demonstrations" / "game-0.jsonl").read_bytes()
    result = run_script(folder, "--out", "run", "--games", "1", "--evaluate", "1")
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    (line,) = result.stderr.strip().splitlines()
    assert "game-0.jsonl: already exists" in line
    assert (folder / "run" / "demonstrations" / "game-0.jsonl").read_bytes() == before


def _facilitator_imports(tree: ast.Module) -> list[tuple[str, str]]:
    """(module, name) of every import from a facilitator package in ``tree``."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("facilitator"):
            found += [(node.module or "", alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            found += [(a.name, "") for a in node.names if a.name.startswith("facilitator")]
    return found


def test_the_script_uses_no_private_name() -> None:
    tree = ast.parse(SCRIPT.read_text(encoding="utf-8"))
    imports = _facilitator_imports(tree)
    assert imports, "the script imports nothing from facilitator"
    for module, name in imports:
        parts = [*module.split("."), name] if name else module.split(".")
        assert not any(p.startswith("_") for p in parts), f"private import {module} {name}"
        assert not module.startswith("facilitator_"), f"{module}: a plugin's own module"
    private = sorted(
        {
            node.attr
            for node in ast.walk(tree)
            if isinstance(node, ast.Attribute) and node.attr.startswith("_")
        }
    )
    assert not private, f"private attributes used: {', '.join(private)}"


def test_the_script_uses_only_documented_names() -> None:
    doc = API_DOC.read_text(encoding="utf-8")
    code_spans = " ".join(re.findall(r"`([^`\n]+)`", doc))
    for module, name in _facilitator_imports(ast.parse(SCRIPT.read_text(encoding="utf-8"))):
        assert f"`{module}`" in doc or f"## `{module}`" in doc, f"{module} is not in docs/api.md"
        if name:
            assert re.search(rf"\b{re.escape(name)}\b", code_spans), f"{name} not documented"


def _shape(text: str) -> list[str]:
    """Output lines with every number replaced, to compare what was printed, not the draws."""
    return [re.sub(r"\d+(\.\d+)?", "#", line) for line in text.splitlines()]


#: Pages whose example scripts are run: each ```python block followed by "prints" and its output.
PAGES = ("api.md", "trajectories.md", "learning.md", "plugins.md", "bingo.md")
EXAMPLES = [
    pytest.param(code, printed, id=f"{page}:{number}")
    for page in PAGES
    if (ROOT / "docs" / page).exists()
    for number, (code, printed) in enumerate(
        EXAMPLE.findall((ROOT / "docs" / page).read_text(encoding="utf-8")), start=1
    )
]


def test_the_api_page_shows_every_example_with_its_output() -> None:
    text = API_DOC.read_text(encoding="utf-8")
    assert len(EXAMPLE.findall(text)) >= 8
    assert len(EXAMPLE.findall(text)) == text.count("```python\n")


@pytest.mark.parametrize("code, printed", EXAMPLES)
def test_doc_examples_print_what_the_page_says(tmp_path: Path, code: str, printed: str) -> None:
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    assert _shape(result.stdout) == _shape(printed)
