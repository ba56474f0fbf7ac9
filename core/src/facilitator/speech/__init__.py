"""Speech identification: staff say behavior commands and confirm them with yes or no.

The recognizer works for any installed activity: its grammar is built from the activity's
repertoire (each behavior's ``phrases``, followed by a player where the behavior takes one)
and the session's players, plus the control words. PocketSphinx loads only when a
recognizer is made, never on import.

- :mod:`~facilitator.speech.grammar`: the sentences and what they mean, as JSGF
- :mod:`~facilitator.speech.pronounce`: a pronunciation for every word, or a clear error
- :mod:`~facilitator.speech.recognizer`: decoding and rejection
- :mod:`~facilitator.speech.confidence`: how sure a result is
- :mod:`~facilitator.speech.listening`: finding utterances in a live stream
- :mod:`~facilitator.speech.audio`: WAV files and the microphone
- :mod:`~facilitator.speech.confirm`: propose, then yes or no
- :mod:`~facilitator.speech.enrol`: a staff member's voice profile (adapting the model)
- :mod:`~facilitator.speech.voice`: voice input for the teaching app
"""

from facilitator.speech.confirm import ConfirmationFlow
from facilitator.speech.grammar import CONTROL_PHRASES, CommandGrammar, Control, Player
from facilitator.speech.results import SpeechResult

__all__ = [
    "CONTROL_PHRASES",
    "CommandGrammar",
    "ConfirmationFlow",
    "Control",
    "Player",
    "SpeechResult",
]
