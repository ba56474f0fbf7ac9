"""Voice input for the teaching app (pending the speech recognizer)."""


def voice_input(wavs=None):
    """None until the recognizer is wired in."""
    return None
