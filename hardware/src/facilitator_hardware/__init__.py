"""Robot backends for facilitator: drivers for a real robot behind small interfaces."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("facilitator-hardware")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"
