"""Helpers shared by the sub-commands: argument checks, output files, progress, tables."""

import argparse
import json
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from facilitator.errors import FacilitatorError

if TYPE_CHECKING:  # the models load only when a command runs, keeping --help fast
    from facilitator.activity import Activity


def add_activity(parser: argparse.ArgumentParser) -> None:
    """The positional ACTIVITY argument."""
    parser.add_argument("activity", metavar="ACTIVITY", help="an installed activity, e.g. bingo")


def add_pronounce(parser: argparse.ArgumentParser) -> None:
    """The repeatable ``--pronounce WORD=PHONES`` option of the commands that listen."""
    parser.add_argument(
        "--pronounce", action="append", default=[], metavar="WORD=PHONES",
        help="a pronunciation in ARPAbet phones for a word the dictionary lacks or says "
        'wrongly, e.g. --pronounce siobhan="SH AH V AO N" (may be repeated)',
    )  # fmt: skip


def pronunciations(pairs: list[str]) -> dict[str, str]:
    """``["word=PH ONES", ...]`` as a mapping; one clear error for a malformed pair."""
    from facilitator.speech.pronounce import check_phones

    out: dict[str, str] = {}
    for pair in pairs:
        word, sep, phones = pair.partition("=")
        if not sep or not word.strip() or not phones.strip():
            raise FacilitatorError(
                f'--pronounce {pair!r}: write WORD=PHONES, e.g. --pronounce siobhan="SH AH V AO N"'
            )
        out[word.strip().lower()] = check_phones(word.strip(), phones)
    return out


def activity(name: str) -> "Activity":
    """The installed activity ``name``, or one clear error."""
    from facilitator.plugins import default_host

    return default_host().activity(name)


def players(value: int | None, activity: "Activity") -> int:
    """A checked player count; the activity's default when not given."""
    if value is None:
        return activity.default_players
    if value < 1:
        raise FacilitatorError(f"--players must be at least 1, got {value}")
    return value


def positive(value: int, option: str) -> int:
    """``value`` if it is at least 1, otherwise one clear error naming ``option``."""
    if value < 1:
        raise FacilitatorError(f"{option} must be at least 1, got {value}")
    return value


def write_json(path: Path, data: object) -> None:
    """Write ``data`` as indented JSON, atomically."""
    from facilitator.jsonio import atomic_write_text

    try:
        atomic_write_text(Path(path), json.dumps(data, indent=2) + "\n")
    except OSError as exc:
        raise FacilitatorError(f"{path}: cannot write ({exc.strerror or exc})") from None


@contextmanager
def progress(description: str) -> Iterator[Callable[[int, int], None]]:
    """A progress bar on standard error for long runs; silent when it is not a terminal."""
    if not sys.stderr.isatty():
        yield lambda done, total: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    with Progress(
        f"[bold]{description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as bar:
        task = bar.add_task(description, total=None)

        def update(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        yield update


def print_table(title: str, columns: list[str], rows: list[list[str]]) -> None:
    """A table on standard output; plain text when standard output is not a terminal."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, title_justify="left", show_lines=False)
    for column in columns:
        table.add_column(column, overflow="fold")
    for row in rows:
        table.add_row(*row)
    Console(width=None if sys.stdout.isatty() else 160).print(table)
