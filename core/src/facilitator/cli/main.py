"""Entry point of the ``facilitator`` command.

Start-up stays fast: sub-command modules are imported only to build their parser, and they
import heavy libraries (scikit-learn, OpenCV, pocketsphinx, Textual) inside ``run``.

Every way a command can fail ends as one line on standard error: a usage error (exit code 2),
a :class:`~facilitator.errors.FacilitatorError` (2), an operating-system error naming a file
(2), standard output that cannot be written, as on a full disk (2). A reader that goes away
(``facilitator rules P | head -1``) ends the command quietly with exit code 141, as for Unix
tools killed by SIGPIPE.
"""

import argparse
import importlib
import os
import re
import sys
import warnings
from collections.abc import Sequence
from typing import Any, NoReturn, TextIO, cast

from facilitator import __version__
from facilitator.errors import FacilitatorError

#: Sub-command modules in the order ``--help`` lists them. Each has ``add_parser`` and ``run``.
COMMANDS = (
    "teach",
    "activities",
    "behaviors",
    "experiment",
    "demo",
    "learn",
    "rules",
    "facilitate",
    "materials",
    "perceive",
    "listen",
    "enroll",
    "robots",
    "run",
)


class UsageError(FacilitatorError):
    """The command line itself is wrong: an unknown option, a missing or malformed value."""


#: argparse words its errors "argument --seed: must be ..."; they are reworded to read as a
#: sentence about the option ("--seed must be ...").
_ARGUMENT_ERROR = re.compile(r"argument (?P<name>[^:]+): (?P<message>.*)", re.DOTALL)
#: Where a parse notes the innermost command's name, for the help an error points to.
_HELP_OF = "_facilitator_help_of"


class ArgumentParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, naming where help is.

    Every sub-parser is one (argparse makes sub-parsers of the parser's own class), the
    plugins' commands' included. An error raises :class:`UsageError` for :func:`main`.
    """

    def parse_known_args(  # type: ignore[override]  # typeshed's overloads, one behaviour
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        """Parse as argparse does, noting the innermost command for the help to name."""
        parsed, extras = super().parse_known_args(args, namespace)
        if not hasattr(parsed, _HELP_OF):  # a sub-command's parser returns first
            setattr(parsed, _HELP_OF, self.prog)
        return parsed, extras

    def parse_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> argparse.Namespace:
        """Parse; arguments no parser knows are an error naming the command they were given to."""
        parsed, extras = self.parse_known_args(args, namespace)
        prog = getattr(parsed, _HELP_OF)
        delattr(parsed, _HELP_OF)
        if extras:
            raise UsageError(f"unrecognized arguments: {' '.join(extras)}; see '{prog} --help'")
        return parsed

    def error(self, message: str) -> NoReturn:
        """Raise the usage error ``message`` as one line, instead of usage and exit."""
        match = _ARGUMENT_ERROR.fullmatch(message)
        if match is not None:
            name, rest = match["name"], match["message"]
            message = f"{name} {rest}" if rest.startswith("must ") else f"{name}: {rest}"
        message = " ".join(message.splitlines())
        raise UsageError(f"{message}; see '{self.prog} --help'")


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The full argument parser, one sub-parser per command module.

    A command that offers the installed activities' options (its module's
    ``ACTIVITY_OPTIONS``) gets them only when ``argv`` names it: finding them loads every
    activity, which ``facilitator --help`` and the other commands need not wait for.
    """
    parser = ArgumentParser(
        prog="facilitator",
        description="Teach a social robot group activities from demonstrations, then let it "
        "facilitate them.",
    )
    parser.add_argument("--version", action="version", version=f"facilitator {__version__}")
    # Sub-parsers are ArgumentParsers of this module (argparse makes them of the parser's own
    # class); the commands' add_parser is typed for any ArgumentParser.
    sub = cast(
        "argparse._SubParsersAction[argparse.ArgumentParser]",
        parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser),
    )
    named = _command_named(argv)
    for name in COMMANDS:
        module = importlib.import_module(f"facilitator.cli.{name}")
        command = module.add_parser(sub)
        command.set_defaults(run=module.run)
        source = getattr(module, "ACTIVITY_OPTIONS", None)
        if source is not None and name == named:
            from facilitator.cli.activity_options import add_options

            add_options(command, command=name, source=source)
    from facilitator.plugins import default_host

    for plugin_command in default_host().commands():
        command = plugin_command.add_parser(sub)
        command.set_defaults(run=plugin_command.run)
    return parser


def _command_named(argv: Sequence[str] | None) -> str | None:
    """The command ``argv`` names: its first word that is not an option (``facilitator`` itself
    takes no option with a value)."""
    words = sys.argv[1:] if argv is None else argv
    return next((word for word in words if not word.startswith("-")), None)


def _warn(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings reach the user as one line each, without source context."""
    print(f"facilitator: warning: {message}", file=sys.stderr)


class _OutputEnded(BaseException):
    """Standard output can take no more; the command stops (a BaseException, so that no
    ``except Exception`` in a command carries on writing)."""


class _ReaderGone(_OutputEnded):
    """Whoever read standard output has gone (a closed pipe)."""


class _OutputFailed(_OutputEnded):
    """Standard output cannot be written (a full disk, an I/O error)."""


class _Output:
    """Standard output, whose write errors stop the command as :class:`_OutputEnded`."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        """Write ``text`` to the stream."""
        try:
            try:
                return self._stream.write(text)
            except UnicodeEncodeError:
                return self._write_undecodable(text)
        except BrokenPipeError:
            raise _ReaderGone from None
        except OSError as exc:
            raise _OutputFailed(exc.strerror or str(exc)) from None

    def _write_undecodable(self, text: str) -> int:
        """Write ``text`` that the stream's encoding refuses, as bytes.

        A name given on the command line in bytes that are not UTF-8 reaches Python as lone
        surrogates (PEP 383); it goes out as the bytes it stands for, as ``ls`` prints it, and
        what the encoding cannot hold otherwise as a backslash escape.
        """
        buffer = getattr(self._stream, "buffer", None)
        if buffer is None:
            raise _OutputFailed("text the output's encoding cannot hold") from None
        encoding = getattr(self._stream, "encoding", None) or "utf-8"
        try:
            data = text.encode(encoding, "surrogateescape")
        except UnicodeEncodeError:
            data = text.encode(encoding, "backslashreplace")
        self._stream.flush()
        buffer.write(data)
        return len(text)

    def flush(self) -> None:
        """Flush the stream."""
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise _ReaderGone from None
        except OSError as exc:
            raise _OutputFailed(exc.strerror or str(exc)) from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _discard_output(stream: TextIO) -> None:
    """Point standard output at the null device, so what is still buffered in ``stream`` goes
    nowhere at exit instead of failing again ("Exception ignored ..."), as Python's
    documentation of SIGPIPE advises."""
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (a test's capture)
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, fd)
    finally:
        os.close(null)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit code."""
    warnings.showwarning = _warn
    stdout = sys.stdout
    sys.stdout = _Output(stdout)  # a stand-in for TextIO, whose writes it checks
    try:
        code = _run(argv)
        sys.stdout.flush()
        return code
    except _ReaderGone:
        _discard_output(stdout)
        return 141  # 128 + SIGPIPE, what a shell reports for a tool a closed pipe ended
    except _OutputFailed as exc:
        _discard_output(stdout)
        print(f"facilitator: error: standard output: cannot write ({exc})", file=sys.stderr)
        return 2
    finally:
        sys.stdout = stdout


def _run(argv: Sequence[str] | None) -> int:
    """Parse ``argv`` and run the command; each error is one line on standard error.

    Warnings (a trajectory's last line cut short, say) are held until the command ends: they
    qualify what it did, so they are shown when it succeeds, and a failure stays one line.
    """
    try:
        with warnings.catch_warnings(record=True) as held:
            parser = build_parser(argv)
            args = parser.parse_args(argv)
            if not hasattr(args, "run"):
                parser.print_help()
                return 2
            code = int(args.run(args) or 0)
        for warning in held:
            _warn(warning.message, warning.category, warning.filename, warning.lineno)
        return code
    except FacilitatorError as exc:
        print(f"facilitator: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("facilitator: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        if exc.filename is None:  # not about a file: a bug to see whole
            raise
        # A file a command did not expect to fail on (a path too long, say): one line still.
        print(f"facilitator: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
