"""What a sub-command module provides, for the core's commands and those plugins add."""

import argparse
from typing import Protocol


class CommandModule(Protocol):
    """A sub-command: it adds its parser, then runs with the parsed arguments."""

    def add_parser(
        self, sub: "argparse._SubParsersAction[argparse.ArgumentParser]"
    ) -> argparse.ArgumentParser:
        """Add the command's parser to ``sub`` and return it."""
        ...

    def run(self, args: argparse.Namespace) -> int:
        """Run the command; returns the exit code."""
        ...
