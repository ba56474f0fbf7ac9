"""Bingo's perception: printable cards, the card reader, help requests from IR frames.

``BingoPerception()`` is what the Bingo activity's ``perception()`` returns. Importing this
package is cheap; OpenCV loads with the modules that use it.
"""
