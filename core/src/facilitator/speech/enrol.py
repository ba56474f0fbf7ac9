"""Enrolment: adapting the acoustic model to one staff member's voice.

A staff member reads a few dozen prompted sentences (:func:`prompts`: the activity's commands
and a few sentences rich in sounds). :func:`adapt` then fits a speaker transform with the
adaptation tools of Debian's ``sphinxtrain``, ``sphinxbase-utils`` and ``pocketsphinx``
packages: ``sphinx_fe`` turns the recordings into cepstra, ``bw`` counts how the model's
Gaussians fit them, ``mllr_solve`` fits one MLLR transform of the means (safe on little
speech), and ``map_adapt`` re-estimates the model itself (MAP) where enough speech was
recorded (:data:`MAP_MIN_S`). PocketSphinx applies an MLLR transform with
``Decoder(mllr=...)`` and loads a MAP-adapted model with ``hmm=``.

``bw`` needs the model's mixture weights, which the wheel ships only as PocketSphinx's
quantised ``sendump``; :func:`sendump_to_mixture_weights` writes them out again, losslessly
(a model read from either file decodes alike).

A profile is a folder, ``<data root>/voices/<name>/`` (the teaching app's data root,
``$XDG_DATA_HOME/facilitator`` by default): ``profile.json`` (:class:`Profile`), the
transform ``mllr_matrix`` or, for MAP, the adapted ``model/``, and the recordings it was made
from. Without the Debian tools :func:`find_tools` says what to install; nothing else needs
them, and a recognizer uses a profile with the wheel alone.

Adaptation must be judged on real speech: a model adapted on synthetic voices hears those
voices far better and real people worse. :func:`held_out_check` decodes recordings the
adaptation did not use.
"""

import functools
import math
import os
import re
import shutil
import struct
import subprocess
import tempfile
import wave
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.models import FrozenModel, Repertoire
from facilitator.speech.grammar import CONTROL_PHRASES, NUMBER_WORDS, Player

#: Speech (seconds) above which "auto" adapts the model itself (MAP) rather than only
#: transforming it (MLLR): MAP re-estimates every Gaussian it has data for, and with a few
#: minutes of speech it fits the sentences read rather than the voice.
MAP_MIN_S = 600.0
#: The tools, and the Debian package each comes in.
TOOLS = {
    "sphinx_fe": "sphinxbase-utils",
    "pocketsphinx_mdef_convert": "pocketsphinx",
    "bw": "sphinxtrain",
    "mllr_solve": "sphinxtrain",
    "map_adapt": "sphinxtrain",
}
#: Where Debian puts sphinxtrain's programs (not on the PATH).
SPHINXTRAIN_DIRS = (Path("/usr/lib/sphinxtrain"), Path("/usr/libexec/sphinxtrain"))
INSTALL = "apt-get install sphinxtrain sphinxbase-utils pocketsphinx"
PROFILE_FILE = "profile.json"
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")
_FEATURES = ["-feat", "1s_c_d_dd", "-svspec", "0-12/13-25/26-38", "-cmn", "current", "-agc",
             "none"]  # fmt: skip

#: Sentences rich in English sounds, read after the commands (from the Harvard sentences).
RICH_SENTENCES = (
    "the birch canoe slid on the smooth planks",
    "glue the sheet to the dark blue background",
    "it is easy to tell the depth of a well",
    "these days a chicken leg is a rare dish",
    "rice is often served in round bowls",
    "the juice of lemons makes fine punch",
    "the box was thrown beside the parked truck",
    "the hogs were fed chopped corn and garbage",
    "four hours of steady work faced us",
    "a large size in stockings is hard to sell",
    "the boy was there when the sun rose",
    "a rod is used to catch pink salmon",
)


class Profile(FrozenModel):
    """One staff member's voice profile, as ``profile.json`` records it."""

    name: str
    method: Literal["mllr", "map"]
    recordings: int = Field(ge=1)
    speech_s: float = Field(ge=0)
    held_out: int = Field(default=0, ge=0)
    held_out_right_before: int = Field(default=0, ge=0)
    held_out_right_after: int = Field(default=0, ge=0)


def voices_root() -> Path:
    """``$XDG_DATA_HOME/facilitator/voices``, or ``~/.local/share/facilitator/voices``."""
    base = os.environ.get("XDG_DATA_HOME", "").strip()
    return (Path(base) if base else Path.home() / ".local" / "share") / "facilitator" / "voices"


def check_name(name: str) -> str:
    """``name`` if it can name a profile folder (letters, digits, ``-`` and ``_``)."""
    if not _NAME.match(name):
        raise FacilitatorError(
            f"voice profile name {name!r}: use letters, digits, - and _ (up to 64), e.g. ann_lee"
        )
    return name


def find_tools(path: str | None = None, dirs: Sequence[Path] = SPHINXTRAIN_DIRS) -> dict[str, Path]:
    """Where each of :data:`TOOLS` is, or one error saying what to install."""
    found: dict[str, Path] = {}
    for tool in TOOLS:
        where = shutil.which(tool, path=path)
        if where is None:
            where = next((str(d / tool) for d in dirs if os.access(d / tool, os.X_OK)), None)
        if where is not None:
            found[tool] = Path(where)
    missing = [t for t in TOOLS if t not in found]
    if missing:
        packages = sorted({TOOLS[t] for t in missing})
        raise FacilitatorError(
            f"enrolment needs {', '.join(missing)} from Debian's {', '.join(packages)} "
            f"(apt-get install {' '.join(packages)}); everything else works without them"
        )
    return found


def prompts(repertoire: Repertoire, players: Sequence[Player]) -> tuple[str, ...]:
    """What a staff member reads: every phrase (a behavior aimed at a player with the players
    named in turn, by name and by seat), every control word, and :data:`RICH_SENTENCES`."""
    names = [p.name.lower() for p in players] + [
        f"player {NUMBER_WORDS[p.seat]}" for p in players if p.seat < len(NUMBER_WORDS)
    ]
    out: list[str] = []
    aimed = 0
    for behavior in repertoire.behaviors:
        for phrase in behavior.phrases:
            if behavior.target == "user" and names:
                out.append(f"{phrase} {names[aimed % len(names)]}")
                aimed += 1
            elif behavior.target == "none":
                out.append(phrase)
    out += [p for ps in CONTROL_PHRASES.values() for p in ps]
    return tuple(" ".join(s.lower().split()) for s in (*out, *RICH_SENTENCES))


# --- the model's files --------------------------------------------------------------------------


def sendump_to_mixture_weights(sendump: Path, out: Path) -> None:
    """Write PocketSphinx's quantised ``sendump`` as SphinxTrain's ``mixture_weights``.

    ``sendump`` holds, after a header of strings, the number of Gaussians per codebook and
    of senones, then for each feature stream and Gaussian one byte per senone: the weight's
    negative log (base 1.0001) shifted right by 10 bits. The weights come back exactly as
    PocketSphinx uses them, in SphinxTrain's layout (senone × stream × Gaussian, float32)
    with its checksum.
    """
    data = sendump.read_bytes()
    position = 0

    def integer() -> int:
        nonlocal position
        if position + 4 > len(data):
            raise DataFileError(f"{sendump}: ends inside its header; not a sendump file")
        (value,) = struct.unpack_from("<I", data, position)
        position += 4
        return int(value)

    title, streams = True, 0
    while (size := integer()) != 0:
        text = data[position : position + size - 1].decode("ascii", "replace")
        position += size
        if title and not text.startswith("BEGIN FILE FORMAT"):
            raise DataFileError(f"{sendump}: not a sendump file")
        title = False
        if text.startswith("cluster_count") and text.split()[1] != "0":
            raise DataFileError(f"{sendump}: clustered mixture weights are not supported")
        if text.startswith("feature_count"):
            streams = int(text.split()[1])
    gaussians, senones = integer(), integer()
    raw = np.frombuffer(data, dtype=np.uint8, offset=position)
    if len(raw) != streams * gaussians * senones:
        raise DataFileError(f"{sendump}: {len(raw)} weights, not {streams}×{gaussians}×{senones}")
    logs = raw.reshape(streams, gaussians, senones).astype(np.float64) * 1024
    weights = np.power(1.0001, -logs).transpose(2, 0, 1).astype("<f4")
    body = struct.pack("<IIII", senones, streams, gaussians, weights.size) + weights.tobytes()
    words = np.frombuffer(body, dtype="<u4").tolist()
    checksum = 0
    for word in words:  # SphinxTrain's checksum: rotate left by 20 bits, add
        checksum = ((checksum << 20 | checksum >> 12) + word) & 0xFFFFFFFF
    head = b"s3\nversion 1.0\nchksum0 yes\n"
    head += b" " * (-(len(head) + 7) % 4) + b"endhdr\n"  # the data starts 4-byte aligned
    out.write_bytes(head + struct.pack("<i", 0x11223344) + body + struct.pack("<I", checksum))


def base_model() -> Path:
    """The wheel's acoustic model folder."""
    from pocketsphinx import get_model_path  # type: ignore[import-untyped]  # no types shipped

    return Path(get_model_path("en-us/en-us"))


def decoder_options(profile: Path | None) -> dict[str, str]:
    """``hmm`` (and ``mllr``) for PocketSphinx's ``Decoder``: the wheel's model, or a profile's."""
    if profile is None:
        return {"hmm": str(base_model())}
    chosen = read_profile(profile)
    if chosen.method == "map":
        return {"hmm": str(profile / "model")}
    return {"hmm": str(base_model()), "mllr": str(profile / "mllr_matrix")}


def read_profile(folder: Path) -> Profile:
    """The profile in ``folder``, checked as far as can be before PocketSphinx reads it; one
    line saying what is wrong otherwise.

    ``profile.json`` must be a profile (one line naming the first problem), the files its
    method needs must be there, and an MLLR transform must have the model's feature streams
    (PocketSphinx applies one stream by stream without checking, and crashes on a mismatch).
    """
    from facilitator.jsonio import read_json_model

    again = f"enroll again: facilitator enroll ACTIVITY --name {folder.name} --force"
    if not (folder / PROFILE_FILE).is_file():
        raise DataFileError(f"{folder}: no {PROFILE_FILE}, so no voice profile; {again}")
    try:
        profile = read_json_model(folder / PROFILE_FILE, Profile, "voice profile")
    except DataFileError as exc:  # read as every file is, in one line; then what to do
        raise DataFileError(f"{exc}; {again}") from None
    needed = folder / ("model" if profile.method == "map" else "mllr_matrix")
    # A transform is a file, an adapted model a folder; anything else (a pipe would block the
    # read) is as good as missing.
    if not (needed.is_dir() if profile.method == "map" else needed.is_file()):
        raise DataFileError(f"{folder}: the profile's {needed.name} is missing; {again}")
    if profile.method == "mllr":
        _check_transform(needed, again)
    return profile


def profile_names(root: Path) -> list[str]:
    """The profiles kept in ``root``, by name: its folders holding a ``profile.json``.

    A folder being written by ``facilitator enroll`` (named with a leading dot) is left out.
    """

    def named(folder: Path) -> bool:
        try:
            check_name(folder.name)
        except FacilitatorError:
            return False
        return (folder / PROFILE_FILE).is_file()

    try:
        folders = list(root.iterdir())
    except OSError:  # no profiles yet, or a folder this user may not read: none to offer
        return []
    return sorted(f.name for f in folders if named(f))


def find_profile(name: str, root: Path) -> Path:
    """The checked folder of the profile ``name`` in ``root``; one line naming those there are."""
    folder = root / check_name(name)
    if not folder.is_dir():
        names = profile_names(root)
        there = f"profiles there: {', '.join(names)}" if names else "there are none yet"
        raise FacilitatorError(
            f"no voice profile {name!r} in {root} ({there}); make one with "
            f"facilitator enroll ACTIVITY --name {name}"
        )
    read_profile(folder)
    return folder


@functools.cache
def _model_streams() -> tuple[int, ...]:
    """The length of each feature stream of the wheel's model, read from its ``means`` header.

    The en-us model keeps its 39 features as three streams of 13, and PocketSphinx applies a
    transform stream by stream without checking that the transform has as many.
    """
    data = (base_model() / "means").read_bytes()
    start = data.index(b"endhdr\n") + len(b"endhdr\n") + 4  # after the byte-order mark
    _, streams, _ = struct.unpack_from("<III", data, start)
    return struct.unpack_from(f"<{streams}I", data, start + 12)


def _check_transform(path: Path, again: str) -> None:
    """One line unless ``path`` is an MLLR transform for the model's streams, as
    ``mllr_solve`` writes it: classes, streams, then per stream its length and, per class,
    the matrix A, the bias b and the variance scale."""
    try:
        words = path.read_text(encoding="ascii").split()
        numbers = [float(w) for w in words]
    except (OSError, ValueError) as exc:  # unreadable, not text, or a word that is no number
        raise DataFileError(f"{path}: not an MLLR transform ({exc}); {again}") from None
    streams = _model_streams()
    if (
        len(numbers) < 2
        or not numbers[0].is_integer()
        or numbers[0] < 1
        or numbers[1] != len(streams)
    ):
        raise DataFileError(
            f"{path}: not an MLLR transform for this model (it needs {len(streams)} feature "
            f"streams); {again}"
        )
    classes, at = int(numbers[0]), 2
    for n, length in enumerate(streams, 1):
        size = classes * (length * length + 2 * length)
        if at >= len(numbers) or numbers[at] != length or len(numbers) < at + 1 + size:
            raise DataFileError(
                f"{path}: stream {n} of the MLLR transform is not of length {length} or is cut "
                f"short; {again}"
            )
        if not all(math.isfinite(x) for x in numbers[at + 1 : at + 1 + size]):
            raise DataFileError(
                f"{path}: the MLLR transform holds a number that is not finite; {again}"
            )
        at += 1 + size


# --- adapting ----------------------------------------------------------------------------------


def _run(tool: Path, arguments: list[str], folder: Path, log: str) -> None:
    """Run ``tool`` in ``folder`` (the tools take paths relative to it), its output to ``log``."""
    with open(folder / log, "w") as out:
        done = subprocess.run(
            [str(tool), *arguments], cwd=folder, stdout=out, stderr=subprocess.STDOUT
        )
    if done.returncode != 0:
        lines = (folder / log).read_text(errors="replace").strip().splitlines() or ["no output"]
        raise FacilitatorError(f"enrolment: {tool.name} failed: {lines[-1].strip()}")


def write_wav(path: Path, samples: np.ndarray) -> None:
    """``samples`` (16 kHz, 16-bit mono) as a WAV file."""
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(16000)
        out.writeframes(np.asarray(samples, dtype="<i2").tobytes())


def adapt(
    recordings: Sequence[tuple[np.ndarray, str]],
    pronunciations: Mapping[str, str],
    out: Path,
    *,
    method: Literal["auto", "mllr", "map"] = "auto",
    tools: Mapping[str, Path] | None = None,
) -> Literal["mllr", "map"]:
    """Adapt the wheel's model to ``recordings`` ((16 kHz samples, sentence said) pairs) and
    write the result into the folder ``out``: ``mllr_matrix``, and ``model/`` for MAP.

    ``pronunciations`` gives every word's phones (the recognizer's own). Returns the method
    used: "auto" is MAP from :data:`MAP_MIN_S` seconds of speech on, MLLR below.
    """
    tools = dict(tools) if tools is not None else find_tools()
    speech_s = sum(len(s) for s, _ in recordings) / 16000
    chosen: Literal["mllr", "map"] = (
        method if method != "auto" else ("map" if speech_s >= MAP_MIN_S else "mllr")
    )
    base = base_model()
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="facilitator-enrol-") as tmp:
        work = Path(tmp)
        model = work / "model"
        model.mkdir()
        for name in ("feat.params", "mdef", "means", "variances", "transition_matrices",
                     "noisedict"):  # fmt: skip
            shutil.copy(base / name, model / name)
        sendump_to_mixture_weights(base / "sendump", model / "mixture_weights")
        (work / "wav").mkdir()
        (work / "mfc").mkdir()
        ids, lines, words = [], [], set()
        for n, (samples, sentence) in enumerate(recordings):
            name = f"u{n:03d}"
            write_wav(work / "wav" / f"{name}.wav", samples)
            said = " ".join(sentence.lower().split())
            words.update(said.split())
            ids.append(name)
            lines.append(f"<s> {said} </s> ({name})")
        unknown = sorted(w for w in words if w not in pronunciations)
        if unknown:
            raise FacilitatorError(f"enrolment: no pronunciation for {', '.join(unknown)}")
        (work / "fileids").write_text("\n".join(ids) + "\n")
        (work / "transcription").write_text("\n".join(lines) + "\n")
        (work / "dict").write_text("".join(f"{w} {pronunciations[w]}\n" for w in sorted(words)))
        fe = ["-argfile", "model/feat.params", "-samprate", "16000", "-c", "fileids",
              "-di", "wav", "-do", "mfc", "-ei", "wav", "-eo", "mfc", "-mswav", "yes"]  # fmt: skip
        _run(tools["sphinx_fe"], fe, work, "fe.log")
        _run(tools["pocketsphinx_mdef_convert"], ["-text", "model/mdef", "model/mdef.txt"], work,
             "mdef.log")  # fmt: skip
        (work / "accum").mkdir()
        counts = ["-hmmdir", "model", "-moddeffn", "model/mdef.txt", "-ts2cbfn", ".ptm.",
                  *_FEATURES, "-dictfn", "dict", "-fdictfn", "model/noisedict", "-ctlfn",
                  "fileids", "-lsnfn", "transcription", "-cepdir", "mfc", "-accumdir",
                  "accum"]  # fmt: skip
        _run(tools["bw"], counts, work, "bw.log")
        _run(tools["mllr_solve"], ["-meanfn", "model/means", "-varfn", "model/variances",
             "-outmllrfn", str(out.resolve() / "mllr_matrix"), "-accumdir", "accum"], work,
             "mllr.log")  # fmt: skip
        if chosen == "map":
            adapted = out / "model"
            if adapted.exists():
                shutil.rmtree(adapted)
            adapted.mkdir()
            for name in ("feat.params", "mdef", "noisedict"):
                shutil.copy(model / name, adapted / name)
            parts = ("means", "variances", "mixture_weights", "transition_matrices")
            arguments = ["-moddeffn", str(model / "mdef.txt"), "-ts2cbfn", ".ptm.",
                         "-accumdir", "accum"]  # fmt: skip
            for part, flag in zip(parts, ("mean", "var", "mixw", "tmat"), strict=True):
                arguments += [f"-{flag}fn", f"model/{part}", f"-map{flag}fn",
                              str(adapted.resolve() / part)]  # fmt: skip
            _run(tools["map_adapt"], arguments, work, "map.log")
    return chosen
