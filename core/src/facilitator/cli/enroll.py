"""``facilitator enroll ACTIVITY --name NAME``: adapt the recognizer to one staff member's voice.

The staff member reads the prompts shown (the activity's commands, the control words and a
dozen sentences rich in sounds), from the microphone, or from recordings made beforehand
(``--prompts`` prints the prompts; ``--wav-dir DIR`` reads ``001.wav``, ``002.wav``, … in
their order). Every fifth command is kept out of the adaptation and decoded before and after
it, on the staff member's own voice. The profile is written to
``<data root>/voices/NAME/`` (:mod:`facilitator.speech.enrol`). Adapting needs Debian's
``sphinxtrain``, ``sphinxbase-utils`` and ``pocketsphinx``; without them the command says
what to install before anything is recorded.
"""

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from facilitator.cli.common import (
    add_activity,
    add_voices,
    file_path,
    plain_text,
    seed_number,
    whole_number,
)
from facilitator.errors import FacilitatorError

#: The longest a prompt's recording may run, in seconds.
MAX_PROMPT_S = 12.0


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "enroll",
        help="adapt speech recognition to one staff member's voice (reads prompted sentences)",
        description="Record a staff member reading prompted sentences (or read recordings of "
        "them) and adapt the acoustic model to that voice with Debian's sphinxtrain tools "
        "(MLLR, or MAP with enough speech). The profile is stored per staff member.",
    )
    add_activity(parser)
    parser.add_argument("--name", type=plain_text, required=True, help="the profile's name")
    parser.add_argument(
        "--prompts", action="store_true", help="print the prompts, one a line, and stop"
    )
    parser.add_argument(
        "--wav-dir", type=file_path, default=None, metavar="DIR",
        help="recordings of the prompts, 001.wav, 002.wav, … (default: the microphone)",
    )  # fmt: skip
    parser.add_argument(
        "--method", choices=("auto", "mllr", "map"), default="auto",
        help="MLLR (a transform, safe on little speech), MAP (re-estimates the model; needs "
        "ten minutes or more) or auto (MAP from ten minutes of speech on)",
    )  # fmt: skip
    add_voices(parser)
    parser.add_argument("--force", action="store_true", help="replace an existing profile")
    parser.add_argument("--device", default=None, metavar="DEVICE", help="microphone to use")
    parser.add_argument("--players", type=whole_number, default=None, help="players named")
    parser.add_argument("--names", type=plain_text, default=None, metavar="NAME,NAME,...")
    parser.add_argument("--seed", type=seed_number, default=0, help="session seed (default 0)")
    return parser


def run(args: argparse.Namespace) -> int:
    """Print the prompts, or record (or read) them, adapt, check and store the profile."""
    import numpy as np

    from facilitator.cli.listen import session
    from facilitator.speech import enrol
    from facilitator.speech.recognizer import recognizer_for

    name = enrol.check_name(args.name)
    repertoire, players = session(args)
    prompts = enrol.prompts(repertoire, players)
    if args.prompts:
        print("\n".join(prompts))
        return 0
    tools = enrol.find_tools()  # before anyone reads a sentence for nothing
    root = args.voices if args.voices is not None else enrol.voices_root()
    target = root / name
    if target.exists() and not args.force:
        raise FacilitatorError(f"{target}: a voice profile exists; give --force to replace it")
    recordings = _read(args.wav_dir, prompts) if args.wav_dir else _record(args.device, prompts)
    base = recognizer_for(repertoire, players)
    grammar = base.grammar
    commands = [i for i, p in enumerate(prompts) if grammar.interpret(p) is not None]
    held = set(commands[4::5])
    words = {w for p in prompts for w in p.split()}
    phones = {w: base.pronunciation(w) or "" for w in words}
    missing = sorted(w for w, p in phones.items() if not p)
    if missing:  # a rich sentence's word the dictionary lacks: guessed as for names
        from facilitator.speech.pronounce import resolve

        phones.update(resolve({w: "a prompt" for w in missing}, lambda w: None))
    pairs = list(zip(recordings, prompts, strict=True))
    used = [pair for i, pair in enumerate(pairs) if i not in held]
    root.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{name}.", dir=root) as tmp:
        folder = Path(tmp)
        print(f"facilitator: adapting to {len(used)} recordings …", file=sys.stderr)
        method = enrol.adapt(used, phones, folder, method=args.method, tools=tools)
        speech_s = sum(len(s) for s, _ in used) / 16000
        draft = enrol.Profile(name=name, method=method, recordings=len(used), speech_s=speech_s)
        (folder / enrol.PROFILE_FILE).write_text(draft.model_dump_json(indent=2) + "\n")
        adapted = recognizer_for(repertoire, players, voice=folder)
        before = sum(_heard(base, recordings[i], prompts[i]) for i in held)
        after = sum(_heard(adapted, recordings[i], prompts[i]) for i in held)
        profile = draft.model_copy(
            update={"held_out": len(held), "held_out_right_before": before,
                    "held_out_right_after": after}
        )  # fmt: skip
        (folder / enrol.PROFILE_FILE).write_text(profile.model_dump_json(indent=2) + "\n")
        kept = folder / "recordings"
        kept.mkdir()
        for i, samples in enumerate(recordings, 1):
            enrol.write_wav(kept / f"{i:03d}.wav", np.asarray(samples, dtype=np.int16))
        if target.exists():
            shutil.rmtree(target)
        folder.rename(target)
        folder.mkdir()  # for the temporary folder's own clean-up
    print(
        f"{target}: {method.upper()} from {len(used)} recordings ({speech_s:.0f} s of speech); "
        f"{len(held)} commands kept out heard right: {before} before, {after} after"
    )
    if after < before:
        print("facilitator: the profile hears the kept-out commands worse than no profile; "
              "record again somewhere quieter, or do without it", file=sys.stderr)  # fmt: skip
    return 0


def _heard(recognizer, samples, sentence: str) -> bool:
    """Whether ``recognizer`` hears ``sentence`` in ``samples`` (the words, not a threshold)."""
    import numpy as np

    pause = np.zeros(8000, dtype=np.int16)
    result = recognizer.decode(np.concatenate([pause, samples, pause]))
    return result.text == sentence


def _read(folder: Path, prompts: tuple[str, ...]) -> list:
    """The recordings ``001.wav`` … of ``folder``, one per prompt, at 16 kHz."""
    from facilitator.speech.audio import read_wav

    paths = [folder / f"{i:03d}.wav" for i in range(1, len(prompts) + 1)]
    absent = [p.name for p in paths if not p.is_file()]
    if absent:
        raise FacilitatorError(
            f"{folder}: no {absent[0]} ({len(absent)} of {len(prompts)} recordings missing); "
            "record each prompt of --prompts as 001.wav, 002.wav, …"
        )
    return [read_wav(p) for p in paths]


def _record(device: str | None, prompts: tuple[str, ...]) -> list:
    """Each prompt read into the microphone: shown, then recorded until the speaker stops."""
    import numpy as np
    from pocketsphinx import Endpointer  # type: ignore[import-untyped]  # no types shipped

    from facilitator.speech.audio import Microphone

    chosen = int(device) if device is not None and device.isdigit() else device
    out = []
    with Microphone(chosen) as microphone:
        for n, prompt in enumerate(prompts, 1):
            print(f"[{n}/{len(prompts)}] say: {prompt}", file=sys.stderr, flush=True)
            endpointer = Endpointer()
            kept: list[np.ndarray] = []
            pending = np.zeros(0, dtype=np.int16)
            started = False
            for block in microphone.blocks():
                pending = np.concatenate([pending, block])
                size = endpointer.frame_bytes // 2
                while len(pending) >= size:
                    frame, pending = pending[:size], pending[size:]
                    speech = endpointer.process(frame.tobytes())
                    if speech is not None:
                        kept.append(np.frombuffer(speech, dtype=np.int16))
                    started = started or endpointer.in_speech
                ended = started and not endpointer.in_speech
                if ended or sum(map(len, kept)) > 16000 * MAX_PROMPT_S:
                    break
            if not kept:
                raise FacilitatorError(f"prompt {n}: no speech heard; check the microphone")
            out.append(np.concatenate(kept))
    return out
