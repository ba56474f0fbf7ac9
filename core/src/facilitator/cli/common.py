"""Helpers shared by the sub-commands: argument types and checks, output files, progress, tables.

The argument types (:func:`seed_number`, :func:`positive_number`, :func:`whole_number`,
:func:`plain_text`, :func:`file_path`) are given as ``type=`` to ``add_argument``, so a bad value
is refused by the parser, as one line, before anything runs; the checks that need the activity
(:func:`players`) or the file system (:func:`check_output`) run first thing in a command.
"""

import argparse
import json
import os
import sys
import unicodedata
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Final

from facilitator.errors import FacilitatorError
from facilitator.limits import MAX_PLAYERS, MAX_SEED

if TYPE_CHECKING:  # the models load only when a command runs, keeping --help fast
    from facilitator.activity import Activity

#: The most games (or demonstrations) one command plays: more than a care home plays in years,
#: and a bound, so that a mistyped count ends at once instead of running for ever.
MAX_GAMES: Final = 10_000
#: The longest name of one file or folder, in bytes (NAME_MAX of Linux's file systems).
NAME_MAX: Final = 255
#: The longest path, in bytes (PATH_MAX on Linux, counting the final NUL).
PATH_MAX: Final = 4096


def whole_number(value: str) -> int:
    """Argument type: a whole number."""
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a whole number") from None


def positive_number(value: str) -> int:
    """Argument type: a whole number of at least 1 and at most :data:`MAX_GAMES` (games,
    demonstrations)."""
    number = whole_number(value)
    if number < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {number}")
    if number > MAX_GAMES:
        shown = str(number) if number < 10**20 else f"a number of {len(str(number))} digits"
        raise argparse.ArgumentTypeError(f"must be at most {MAX_GAMES}, got {shown}")
    return number


def seed_number(value: str) -> int:
    """Argument type: a seed numpy takes, 0 to :data:`MAX_SEED`."""
    number = whole_number(value)
    if not 0 <= number <= MAX_SEED:
        raise argparse.ArgumentTypeError(
            f"must be 0 or more and at most {MAX_SEED} (32 bits), got {number}"
        )
    return number


def plain_text(value: str) -> str:
    """Argument type: text that can be written to a file: UTF-8, without control characters.

    The command line hands undecodable bytes over as lone surrogates; they cannot be saved.
    """
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        shown = os.fsencode(value).decode("utf-8", "backslashreplace")
        raise argparse.ArgumentTypeError(
            f"'{shown}' is not valid text (its bytes are not UTF-8); type it again"
        ) from None
    if any(unicodedata.category(c) == "Cc" for c in value):
        raise argparse.ArgumentTypeError(
            f"{value!r} holds a control character (a tab or line break); leave it out"
        )
    return value


def file_path(value: str) -> Path:
    """Argument type: a file or folder path that is not empty and not too long for the system.

    An empty path would mean the current folder; an over-long name fails at the first use.
    """
    if not value:
        raise argparse.ArgumentTypeError("is empty; give a file or folder name")
    if "\0" in value:
        raise argparse.ArgumentTypeError(f"{value!r} holds a NUL character; no path can")
    size = len(os.fsencode(value))
    if size >= PATH_MAX:
        raise argparse.ArgumentTypeError(
            f"is {size} bytes long; a path is at most {PATH_MAX - 1} bytes"
        )
    for part in Path(value).parts:
        size = len(os.fsencode(part))
        if size > NAME_MAX:
            raise argparse.ArgumentTypeError(
                f"{part[:24]}…: a name of {size} bytes; a file or folder name is at most "
                f"{NAME_MAX} bytes"
            )
    return Path(value)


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


def add_voices(parser: argparse.ArgumentParser) -> None:
    """``--voices DIR``: where voice profiles are kept (``facilitator enroll`` writes them)."""
    parser.add_argument(
        "--voices", type=file_path, default=None, metavar="DIR",
        help="where profiles are kept (default: $XDG_DATA_HOME/facilitator/voices)",
    )  # fmt: skip


def add_voice(parser: argparse.ArgumentParser) -> None:
    """``--voice NAME`` and ``--voices DIR`` of the commands that listen."""
    parser.add_argument(
        "--voice", type=plain_text, default=None, metavar="NAME",
        help="listen with this staff member's voice profile, made with facilitator enroll "
        "(default: the standard model)",
    )  # fmt: skip
    add_voices(parser)


def voice_profile(args: argparse.Namespace) -> Path | None:
    """The checked profile folder ``--voice`` names in ``--voices``, or None without
    ``--voice``; one line for an unknown name (naming those there are) or a broken profile."""
    if args.voice is None:
        return None
    from facilitator.speech.enrol import find_profile, voices_root

    return find_profile(args.voice, args.voices if args.voices is not None else voices_root())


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


def activity(name: str, args: argparse.Namespace | None = None) -> "Activity":
    """The installed activity ``name``, or one clear error.

    With ``args`` of a command that offers activity options (``ACTIVITY_OPTIONS``),
    the activity is set up with those given, for the rest of the process.
    """
    from facilitator.cli.activity_options import values_of
    from facilitator.plugins import default_host

    host = default_host()
    chosen = host.activity(name)
    if args is None or not hasattr(args, "activity_options"):
        return chosen
    return host.configure(name, values_of(args, name, purpose="set up games"))


def player_limit(activity: "Activity | None" = None) -> int:
    """The most players ``activity`` allows: its ``max_players``, at most :data:`MAX_PLAYERS`."""
    declared = getattr(activity, "max_players", MAX_PLAYERS)
    return min(declared, MAX_PLAYERS) if isinstance(declared, int) else MAX_PLAYERS


def check_players(value: int, limit: int = MAX_PLAYERS) -> int:
    """``value`` if it lies between 1 and ``limit``, otherwise one line naming ``--players``."""
    if not 1 <= value <= limit:
        raise FacilitatorError(f"--players must be between 1 and {limit}, got {value}")
    return value


def players(value: int | None, activity: "Activity") -> int:
    """A checked player count for ``activity``; its default when not given.

    Every command that takes ``--players`` checks it here, against :func:`player_limit`.
    """
    if value is None:
        return activity.default_players
    if value < 1:
        raise FacilitatorError(f"--players must be at least 1, got {value}")
    return check_players(value, player_limit(activity))


def check_output(path: Path, *, force: bool) -> None:
    """One line unless ``path`` may be written: new, or an existing regular file and ``force``.

    Commands call it before their long work, so nothing is computed only to be refused; the
    writer checks again (atomically) when it writes.
    """
    from facilitator.jsonio import OutputExistsError
    from facilitator.jsonio import check_output as check

    try:
        check(Path(path), overwrite=force)
    except OutputExistsError:
        raise FacilitatorError(
            f"{path}: already exists; add --force to replace it, or choose another file name"
        ) from None


def write_json(path: Path, data: object, *, force: bool = False) -> None:
    """Write ``data`` as indented JSON, atomically; an existing file only with ``force``."""
    from facilitator.jsonio import atomic_write_text

    atomic_write_text(Path(path), json.dumps(data, indent=2) + "\n", overwrite=force)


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
