"""Trivia for facilitator: a team quiz the robot hosts, as an installable activity plugin."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("facilitator-trivia")
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0.0.0"
