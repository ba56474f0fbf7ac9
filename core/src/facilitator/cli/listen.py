"""``facilitator listen ACTIVITY [--wav FILE ...]``: say commands and see what is understood.

Prints one JSON line per utterance: the text heard, the command identified (behavior and
target) or control word, or neither when the speech was not understood, the confidence, and
the decode time. Recordings are read block by block, so an hour-long one takes no more memory
than a short one, and split into utterances by the same endpointer as the microphone, so one
file may hold several commands. Without ``--wav`` it listens to the microphone until
interrupted (Ctrl+C). ``--voice NAME`` listens with a staff member's voice profile
(``facilitator enroll``).
"""

import argparse
import json
import sys

from facilitator.cli.common import (
    add_activity,
    add_pronounce,
    add_voice,
    file_path,
    plain_text,
    pronunciations,
    seed_number,
    voice_profile,
    whole_number,
)
from facilitator.errors import FacilitatorError


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "listen",
        help="recognize spoken commands for an activity (microphone or WAV files)",
        description="Recognize spoken behavior commands and control words (yes, no, undo, "
        "pause, resume, new game) for an activity's session, printing one JSON line per "
        "utterance. Players are named by name or as 'player N'.",
    )
    add_activity(parser)
    parser.add_argument(
        "--wav", type=file_path, nargs="+", default=None, metavar="FILE",
        help="16-bit PCM WAV recordings to decode (any common rate); default: the microphone",
    )  # fmt: skip
    parser.add_argument(
        "--players",
        type=whole_number,
        default=None,
        help="players in the session (default: the activity's)",
    )
    parser.add_argument(
        "--names", type=plain_text, default=None, metavar="NAME,NAME,...",
        help="the players' names, in seat order (default: the simulator's)",
    )  # fmt: skip
    parser.add_argument(
        "--seed",
        type=seed_number,
        default=0,
        help="session seed, which names the players (default 0)",
    )
    add_pronounce(parser)
    add_voice(parser)
    parser.add_argument(
        "--device", default=None, metavar="DEVICE",
        help="microphone to use: its number or part of its name (default: the system's)",
    )  # fmt: skip
    parser.add_argument(
        "--min-confidence", type=float, default=None, metavar="P",
        help="reject results below this confidence (0 to 1; default: the fitted threshold)",
    )  # fmt: skip
    return parser


def session(args: argparse.Namespace):
    """The activity's repertoire and the session's players, as the grammar names them."""
    from facilitator.cli.common import activity, players
    from facilitator.speech.grammar import players_of

    chosen = activity(args.activity)
    names = None
    if args.names is not None:
        names = [n.strip() for n in args.names.split(",")]
        if not all(names):
            raise FacilitatorError("--names: a name is empty; write e.g. --names Mary,John,Ann")
    # The names give the count when --players does not; either way it is checked as one.
    given = args.players if args.players is not None or names is None else len(names)
    count = players(given, chosen)
    if names is not None and len(names) != count:
        raise FacilitatorError(
            f"--names gives {len(names)} names for {count} players; give one name per player"
        )
    observation = chosen.simulator().reset(seed=args.seed, players=count, names=names)
    return chosen.repertoire(), players_of(observation.users)


def line(result) -> str:
    """One utterance as a JSON line."""
    command = result.command.model_dump(mode="json") if result.command is not None else None
    record = {
        "source": result.source,
        "start_s": result.start_s,
        "end_s": result.end_s,
        "text": result.text,
        "command": command,
        "control": result.control,
        "understood": result.understood,
        "confidence": result.confidence,
        "decode_ms": result.decode_ms,
    }
    if result.latency_ms is not None:
        record["latency_ms"] = result.latency_ms
    return json.dumps(record, ensure_ascii=False)


def run(args: argparse.Namespace) -> int:
    """Decode the recordings (or the microphone), printing a line per utterance."""
    from facilitator.speech.audio import open_wav
    from facilitator.speech.listening import Listener
    from facilitator.speech.recognizer import RecognizerSettings, recognizer_for

    if args.min_confidence is not None and not 0 <= args.min_confidence <= 1:
        raise FacilitatorError(
            f"--min-confidence must be between 0 and 1, got {args.min_confidence}"
        )
    if args.wav is not None and args.device is not None:
        raise FacilitatorError("--device picks a microphone; leave it out with --wav")
    if args.voices is not None and args.voice is None:
        raise FacilitatorError("--voices says where profiles are; name one with --voice NAME")
    given = pronunciations(args.pronounce)
    profile = voice_profile(args)
    repertoire, players = session(args)
    # Check every file first, so a bad one is reported before any decoding starts; each is
    # then read in blocks, never whole.
    recordings = [open_wav(path) for path in args.wav or ()]
    settings = RecognizerSettings(min_confidence=args.min_confidence)
    recognizer = recognizer_for(
        repertoire, players, voice=profile, settings=settings, pronunciations=given
    )

    def emit(results) -> None:
        for result in results:
            print(line(result), flush=True)

    if args.wav is not None:
        for recording in recordings:
            listener = Listener(recognizer, source=str(recording.path))
            heard = False
            for block in recording.blocks():
                results = listener.feed(block)
                heard = heard or bool(results)
                emit(results)
            results = listener.finish()
            emit(results)
            if not (heard or results):
                print(f"facilitator: {recording.path}: no speech heard", file=sys.stderr)
        return 0
    from facilitator.speech.audio import Microphone

    device = int(args.device) if args.device is not None and args.device.isdigit() else args.device
    listener = Listener(recognizer, source="microphone")
    with Microphone(device) as microphone:
        print(f"facilitator: listening on {microphone.name!r}; Ctrl+C to stop", file=sys.stderr)
        for block in microphone.blocks():
            emit(listener.feed(block))
    return 0
