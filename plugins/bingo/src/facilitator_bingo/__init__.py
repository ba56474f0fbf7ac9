"""Bingo for facilitator: the paper's group activity, as an installable activity plugin."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("facilitator-bingo")
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0.0.0"
