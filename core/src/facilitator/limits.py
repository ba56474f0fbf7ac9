"""The sizes every part of the system holds to, in a module that imports nothing.

The command line checks its arguments against them before any data model loads, and the data
models refuse files beyond them.
"""

from typing import Final

#: The most players (and seats) a game or a room may have, whatever the activity: the teaching
#: app's set-up takes twelve, and a typo (10000) would otherwise make files and memory grow
#: without use. An activity may allow fewer (``Activity.max_players``).
MAX_PLAYERS: Final = 12
#: The most a step number, count or step index may be. No game lasts a billion steps, and a
#: bound far below 2**53 keeps every such number exact as the float a feature is made of,
#: so a file cannot hand the learner a number too large to convert.
MAX_COUNT: Final = 10**9
#: The largest seed: numpy's generators take seeds of 32 bits.
MAX_SEED: Final = 2**32 - 1
