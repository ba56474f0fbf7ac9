"""facilitator: a social robot learns group activities from staff demonstrations.

The core knows no activity. Activities (Bingo, Trivia, ...) are plugins found through the
``facilitator`` entry-point group; they mark their hook implementations with
``@hookimpl`` (``from facilitator import hookimpl``), the hooks being those of
:mod:`facilitator.hookspecs`. Importing this package is cheap: it loads pluggy and nothing
heavy; scikit-learn, OpenCV, pocketsphinx and Textual load only where they are used.
"""

from importlib.metadata import PackageNotFoundError, version

import pluggy

try:
    __version__ = version("facilitator")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0"

# Defined here rather than in ``hookspecs`` so that a plugin module importing the marker does
# not import the activity contract (and pydantic) before its hooks are called.
hookimpl = pluggy.HookimplMarker("facilitator")

__all__ = ["__version__", "hookimpl"]
