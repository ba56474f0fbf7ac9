"""Readable colours in every theme: the text colours the app uses, made to contrast with the
backgrounds they are drawn on at least as much as WCAG's 4.5:1 asks of normal text.

Textual's light theme draws warnings and successes in shades that reach only about 3.3:1 on
its background, and its muted foreground (used for "occluded", "no request", hints) about
4:1; the dark theme's secondary colour reaches 3.4:1 on a panel. This moves such a colour
towards the theme's foreground until it is readable on the screen's background, on surfaces
(tables, dialogs) and on panels alike, and leaves colours that already are untouched.
"""

from collections.abc import Mapping

from textual.color import Color

#: The theme variables the app writes text in.
TEXT_COLOURS = (
    "foreground-muted",
    "text-primary",
    "text-secondary",
    "text-warning",
    "text-success",
    "text-error",
)
#: The theme variables text is drawn on: the screen, tables and dialogs, panels.
BACKGROUNDS = ("background", "surface", "panel")
MINIMUM = 4.5


def luminance(colour: Color) -> float:
    """WCAG relative luminance of an opaque colour."""

    def channel(value: int) -> float:
        """One sRGB channel, linearised."""
        v = value / 255
        return v / 12.92 if v <= 0.03928 else ((v + 0.055) / 1.055) ** 2.4

    return 0.2126 * channel(colour.r) + 0.7152 * channel(colour.g) + 0.0722 * channel(colour.b)


def contrast(a: Color, b: Color) -> float:
    """WCAG contrast ratio of two opaque colours, from 1 to 21."""
    high, low = sorted((luminance(a), luminance(b)), reverse=True)
    return (high + 0.05) / (low + 0.05)


def readable(variables: Mapping[str, str], minimum: float = MINIMUM) -> dict[str, str]:
    """``variables`` with each text colour moved towards the foreground until readable on
    every one of :data:`BACKGROUNDS`."""
    out = dict(variables)
    try:
        background = Color.parse(variables["background"])
        foreground = Color.parse(variables["foreground"])
        grounds = [Color.parse(variables[name]) for name in BACKGROUNDS]
    except Exception:  # a theme without these variables (or with odd ones) stays as it is
        return out
    # A translucent surface is seen over the screen's background.
    grounds = [background.blend(g, g.a).with_alpha(1.0) for g in grounds]
    for name in TEXT_COLOURS:
        if name not in variables:
            continue
        try:
            colour = Color.parse(variables[name])
        except Exception:
            continue
        colour = background.blend(colour, colour.a).with_alpha(1.0)
        step = 0
        while min(contrast(colour, g) for g in grounds) < minimum and step < 20:
            colour = colour.blend(foreground, 0.1)
            step += 1
        out[name] = colour.hex
    return out
