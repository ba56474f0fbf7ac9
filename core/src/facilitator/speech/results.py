"""What the recognizer reports for one utterance: the words heard and what they mean."""

from pydantic import Field

from facilitator.models import Command, FrozenModel
from facilitator.speech.grammar import Control


class SpeechResult(FrozenModel):
    """One utterance, decoded.

    ``text`` is what the decoder heard (empty when it heard nothing it could place);
    ``command`` or ``control`` is set when the words are a sentence of the grammar said with
    enough confidence, and both are None for speech that is "not understood". ``confidence``
    (0 to 1) says how well the best sentence fits the audio compared with any sound at all.
    ``decode_ms`` is the processor time spent decoding the utterance; ``latency_ms`` the time
    from the end of speech to the result (live audio only). ``start_s`` and ``end_s`` place
    the utterance in its recording or stream.
    """

    text: str
    command: Command | None = None
    control: Control | None = None
    confidence: float = Field(ge=0.0, le=1.0)
    decode_ms: float = Field(ge=0.0)
    latency_ms: float | None = None
    start_s: float = Field(default=0.0, ge=0.0)
    end_s: float = Field(default=0.0, ge=0.0)
    source: str | None = None

    @property
    def understood(self) -> bool:
        """True when the utterance was a command or a control word."""
        return self.command is not None or self.control is not None
