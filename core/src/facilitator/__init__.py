"""facilitator: a social robot learns group activities from staff demonstrations.

The core knows no activity. Activities (Bingo, Trivia, ...) are plugins found through the
``facilitator`` entry-point group. Importing this package is cheap: heavy libraries
(scikit-learn, OpenCV, pocketsphinx, Textual) load only where they are used.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("facilitator")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0"

__all__ = ["__version__"]
