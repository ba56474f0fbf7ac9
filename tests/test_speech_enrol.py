"""Enrolment: a staff member's voice profile, from prompts to an adapted recognizer.

What runs everywhere: the prompts, the lossless conversion of the wheel's ``sendump`` into the
``mixture_weights`` SphinxTrain needs (a model read from either decodes alike), the profile's
checks, and the one line saying what to install when Debian's tools are missing. The round
trip through ``bw`` and ``mllr_solve`` (``facilitator enroll`` on recordings, then a
recognizer with the profile) needs Debian's ``sphinxtrain``, ``sphinxbase-utils`` and
``pocketsphinx`` and is skipped without them. Its recordings are espeak-ng's: they test the
mechanics only, never whether adaptation helps (a model adapted on synthetic voices hears
them better and real people worse).
"""

import shutil

import numpy as np
import pytest
from test_speech_recognizer import espeak, espeak_all, hear, meanings

from facilitator.cli.main import main
from facilitator.errors import DataFileError, FacilitatorError
from facilitator.speech import enrol
from facilitator.speech.audio import read_wav
from facilitator.speech.grammar import players_of
from facilitator.speech.recognizer import CommandRecognizer


def tools_or_skip() -> dict:
    try:
        return enrol.find_tools()
    except FacilitatorError as exc:
        pytest.skip(str(exc))


def test_without_the_tools_enrolment_says_what_to_install():
    with pytest.raises(FacilitatorError) as caught:
        enrol.find_tools(path="", dirs=())
    message = str(caught.value)
    assert "apt-get install" in message and "sphinxtrain" in message
    assert "sphinxbase-utils" in message and "\n" not in message


def test_the_prompts_say_every_phrase_and_control_word(bingo):
    observation = bingo.simulator().reset(seed=0, players=bingo.default_players)
    players = players_of(observation.users)
    prompts = enrol.prompts(bingo.repertoire(), players)
    for behavior in bingo.repertoire().behaviors:
        for phrase in behavior.phrases:
            assert any(p.startswith(phrase) for p in prompts), phrase
    assert {"yes", "no", "undo", "new game"} <= set(prompts)
    assert set(enrol.RICH_SENTENCES) <= set(prompts)
    assert 30 <= len(prompts) <= 60


def test_the_wheels_sendump_becomes_mixture_weights_that_decode_alike(tmp_path, audio_folder):
    """A model folder with the converted ``mixture_weights`` and no ``sendump`` scores an
    utterance exactly as the wheel's model does."""
    from pocketsphinx import Decoder, get_model_path

    base = enrol.base_model()
    converted = tmp_path / "model"
    converted.mkdir()
    for name in ("feat.params", "mdef", "means", "variances", "transition_matrices", "noisedict"):
        shutil.copy(base / name, converted / name)
    enrol.sendump_to_mixture_weights(base / "sendump", converted / "mixture_weights")
    samples = read_wav(espeak(audio_folder, "remove markers player two"))
    heard = []
    for hmm in (base, converted):
        decoder = Decoder(
            hmm=str(hmm),
            dict=get_model_path("en-us/cmudict-en-us.dict"),
            lm=get_model_path("en-us/en-us.lm.bin"),
            loglevel="FATAL",
        )
        decoder.start_utt()
        decoder.process_raw(samples.tobytes(), full_utt=True)
        decoder.end_utt()
        heard.append((decoder.hyp().hypstr, decoder.hyp().score))
    assert heard[0] == heard[1] and heard[0][0]


def test_a_file_that_is_no_sendump_is_one_clear_error(tmp_path):
    bad = tmp_path / "sendump"
    bad.write_bytes(b"\x05\x00\x00\x00nope\x00\x00\x00\x00\x00")
    with pytest.raises(DataFileError, match="not a sendump file"):
        enrol.sendump_to_mixture_weights(bad, tmp_path / "mixture_weights")


def test_a_profile_name_must_be_a_plain_folder_name():
    assert enrol.check_name("ann_lee-2") == "ann_lee-2"
    for bad in ("", "../x", "a b", "x" * 65):
        with pytest.raises(FacilitatorError, match="voice profile name"):
            enrol.check_name(bad)


def test_a_folder_without_a_profile_is_one_clear_error(tmp_path, bingo):
    with pytest.raises(DataFileError, match="no voice profile"):
        CommandRecognizer(bingo.repertoire(), voice=tmp_path)


@pytest.fixture(scope="module")
def audio_folder(tmp_path_factory):
    return tmp_path_factory.mktemp("enrol")


def test_enroll_without_the_tools_says_what_to_install(capsys, monkeypatch, tmp_path, bingo):
    monkeypatch.setattr(enrol, "SPHINXTRAIN_DIRS", ())
    monkeypatch.setenv("PATH", str(tmp_path))
    code = main(["enroll", "bingo", "--name", "ann", "--voices", str(tmp_path / "v")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("facilitator: error: enrolment needs")
    assert "apt-get install" in err and not (tmp_path / "v").exists()


def test_enroll_prints_the_prompts(capsys, bingo):
    assert main(["enroll", "bingo", "--name", "ann", "--prompts"]) == 0
    printed = capsys.readouterr().out.splitlines()
    observation = bingo.simulator().reset(seed=0, players=bingo.default_players)
    assert printed == list(enrol.prompts(bingo.repertoire(), players_of(observation.users)))


@pytest.mark.parametrize("method", ["mllr", "map"])
def test_enrolment_round_trip_makes_a_profile_a_recognizer_uses(capsys, tmp_path, bingo, method):
    """Mechanics only (synthetic speech): the prompts are recorded, ``facilitator enroll``
    adapts to them (an MLLR transform, or a MAP-adapted model), stores the profile, and a
    recognizer with it decodes a command."""
    tools_or_skip()
    assert main(["enroll", "bingo", "--name", "ann", "--prompts"]) == 0
    prompts = capsys.readouterr().out.splitlines()
    espeak_all(tmp_path, [(p, "en-gb-x-rp", 150) for p in prompts])
    recordings = tmp_path / "recordings"
    recordings.mkdir()
    for n, prompt in enumerate(prompts, 1):
        shutil.copy(espeak(tmp_path, prompt, "en-gb-x-rp", 150), recordings / f"{n:03d}.wav")
    voices = tmp_path / "voices"
    command = ["enroll", "bingo", "--name", "ann", "--wav-dir", str(recordings)]
    command += ["--method", method]
    assert main([*command, "--voices", str(voices)]) == 0
    out = capsys.readouterr().out
    assert method.upper() in out and "kept out heard right" in out
    folder = voices / "ann"
    profile = enrol.read_profile(folder)
    assert profile.method == method and profile.name == "ann"
    assert profile.recordings + profile.held_out == len(prompts) and profile.held_out > 0
    assert (folder / "mllr_matrix").is_file()
    if method == "map":
        assert {"means", "variances", "mixture_weights"} <= {
            p.name for p in (folder / "model").iterdir()
        }
        assert enrol.decoder_options(folder) == {"hmm": str(folder / "model")}
    else:
        assert enrol.decoder_options(folder)["mllr"] == str(folder / "mllr_matrix")
    assert len(list((folder / "recordings").glob("*.wav"))) == len(prompts)
    assert main([*command, "--voices", str(voices)]) == 2  # exists: needs --force
    assert "--force" in capsys.readouterr().err
    observation = bingo.simulator().reset(seed=0, players=bingo.default_players)
    recognizer = CommandRecognizer(bingo.repertoire(), players_of(observation.users), voice=folder)
    assert recognizer.voice == folder
    said = read_wav(espeak(tmp_path, "tell a joke", "en-gb-x-rp", 150))
    assert meanings(hear(recognizer, np.asarray(said))) == ["joke"]
