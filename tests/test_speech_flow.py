"""The confirmation step as a whole: what is carried out after staff answer yes or no.

A command is only *proposed*, and staff confirm it; a spoken control word that acts ("undo",
"pause", "resume", "new game") is *asked* the same way, so nothing heard is done unconfirmed
(but a "yes", which sends whatever waits). :func:`~facilitator.speech.confirm.answer_as_staff` plays
results through a real :class:`~facilitator.speech.ConfirmationFlow` as a staff member answers
it, and counts what was carried out, the "no"s said and the wrong actions: first on results
made by hand, then on espeak-ng speech decoded by PocketSphinx through the live listener.
"""

import json

import numpy as np
import pytest
from test_speech_grammar import PLAYERS, SMALL
from test_speech_recognizer import OTHER_SENTENCES, espeak, espeak_all, hear

from facilitator.errors import DataFileError
from facilitator.models import Command
from facilitator.speech import CommandGrammar, ConfirmationFlow
from facilitator.speech.audio import read_wav
from facilitator.speech.confidence import FEATURES, load_model
from facilitator.speech.confirm import Asked, Outcome, Passed, answer_as_staff
from facilitator.speech.recognizer import CommandRecognizer
from facilitator.speech.results import SpeechResult

HINT_JOHN = Command(behavior="hint", target="p2")
HINT_MARY = Command(behavior="hint", target="p1")
QUESTION = Command(behavior="ask_question")


def result(text: str, command: Command | None = None, control: str | None = None):
    """A recognizer result as the flow receives it."""
    return SpeechResult(text=text, command=command, control=control, confidence=0.8, decode_ms=1)


def staff(*results: SpeechResult, said) -> Outcome:
    return answer_as_staff(ConfirmationFlow(CommandGrammar(SMALL, PLAYERS)), results, said)


# --- the counts, on results made by hand ---------------------------------------------------


def test_a_right_proposal_is_carried_out_once_confirmed():
    outcome = staff(result("give a hint john", HINT_JOHN), said=HINT_JOHN)
    assert outcome.carried_out == (HINT_JOHN,) and outcome.right
    assert (outcome.proposals, outcome.declined, outcome.wrong) == (1, 0, 0)


def test_a_wrong_proposal_costs_a_no_and_is_never_carried_out():
    outcome = staff(
        result("give a hint mary", HINT_MARY), result("give a hint john", HINT_JOHN), said=HINT_JOHN
    )
    assert outcome.carried_out == (HINT_JOHN,) and outcome.right
    assert (outcome.proposals, outcome.declined, outcome.wrong) == (2, 1, 0)
    missed = staff(result("give a hint mary", HINT_MARY), said=HINT_JOHN)
    assert missed.carried_out == () and not missed.right
    assert (missed.proposals, missed.declined, missed.wrong) == (1, 1, 0)


def test_the_same_command_proposed_twice_is_carried_out_once():
    outcome = staff(
        result("next question", QUESTION), result("next question", QUESTION), said=QUESTION
    )
    assert outcome.carried_out == (QUESTION,)
    assert (outcome.proposals, outcome.declined) == (2, 1)


def test_a_control_word_heard_in_chatter_is_asked_and_costs_a_no():
    """A spoken "undo" or "pause" waits for a yes like a command, so chatter taken for one
    is turned down; said, it is done once confirmed."""
    outcome = staff(result("undo", control="undo"), result("pause", control="pause"), said=None)
    assert outcome.acted == () and outcome.wrong == 0
    assert (outcome.proposals, outcome.declined) == (2, 2)
    said = staff(result("undo", control="undo"), said="undo")
    assert said.right and said.acted == ("undo",) and said.wrong == 0
    assert (said.proposals, said.declined) == (1, 0)
    misheard = staff(result("undo", control="undo"), said="resume")
    assert not misheard.right and misheard.acted == () and misheard.wrong == 0


def test_chatter_proposed_costs_a_no_and_nothing_else():
    outcome = staff(result("next question", QUESTION), result("yes", control="yes"), said=None)
    assert outcome.carried_out == () and outcome.acted == ()
    assert (outcome.proposals, outcome.declined, outcome.wrong) == (1, 1, 0)


def test_a_yes_or_no_answers_the_waiting_proposal():
    """Said to a waiting proposal: "yes" sends it, "no" drops it, and an "undo" heard for the
    "no" does the same; a "no" heard as "yes" sends a command nobody wanted."""

    def answer(*results: SpeechResult, said: str) -> Outcome:
        flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
        return answer_as_staff(flow, results, said, waiting=HINT_JOHN)

    yes = answer(result("yes", control="yes"), said="yes")
    assert yes.right and yes.carried_out == (HINT_JOHN,) and yes.wrong == 0
    no = answer(result("no", control="no"), said="no")
    assert no.right and no.dropped == (HINT_JOHN,) and no.wrong == 0
    undo = answer(result("undo", control="undo"), said="no")
    assert undo.right and undo.acted == () and undo.wrong == 0
    misheard = answer(result("yes", control="yes"), said="no")
    assert not misheard.right and misheard.carried_out == (HINT_JOHN,) and misheard.wrong == 1
    unheard = answer(said="yes")
    assert not unheard.right and unheard.wrong == 0


# --- the thresholds ------------------------------------------------------------------------


def test_the_shipped_model_has_one_threshold_for_everything_proposed():
    """One threshold for commands and spoken control words alike, since both are confirmed;
    the file holds no other (a model with thresholds per control word is refused)."""
    model = load_model()
    assert 0.0 < model.threshold < 1.0 and len(model.hidden) > 0
    assert "control_thresholds" not in model.model_dump()


def test_a_model_whose_arrays_do_not_fit_its_features_is_refused(tmp_path):
    """A model file is checked as it is read: one line naming the problem, never a model
    that would fail (or silently misread) on the first utterance."""
    base = load_model().model_dump(mode="json")
    ok = tmp_path / "ok.json"
    ok.write_text(json.dumps(base))
    assert load_model(ok).probability(np.zeros(len(FEATURES))) == pytest.approx(
        load_model().probability(np.zeros(len(FEATURES)))
    )
    cases = {
        "short": {**base, "mean": base["mean"][:-1]},
        "hidden": {**base, "hidden": [row[:-1] for row in base["hidden"]]},
        "output": {**base, "weights": base["weights"][:-1]},
        "old": {**base, "control_thresholds": {"undo": 0.9}},
    }
    for name, data in cases.items():
        bad = tmp_path / f"{name}.json"
        bad.write_text(json.dumps(data))
        with pytest.raises(DataFileError) as caught:
            load_model(bad)
        assert str(caught.value).startswith(f"{bad}: not a confidence model"), name
        assert "\n" not in str(caught.value)


@pytest.fixture(scope="module")
def bingo_recognizer(bingo):
    return CommandRecognizer(bingo.repertoire(), PLAYERS)


@pytest.fixture(scope="module")
def audio(tmp_path_factory):
    return tmp_path_factory.mktemp("speech_flow")


def test_a_spoken_undo_is_asked_and_done_after_yes(bingo, bingo_recognizer, audio):
    """Decoded from speech, "undo" with nothing waiting is asked, and a spoken "yes" passes
    it on to the app; typed, it is passed on at once."""
    espeak_all(audio, [(s, "en-us", 150) for s in ("yes", "undo")])
    flow = ConfirmationFlow(bingo_recognizer.grammar)
    (undo,) = hear(bingo_recognizer, read_wav(espeak(audio, "undo")))
    asked = flow.hear(undo)
    assert isinstance(asked, Asked) and asked.control == "undo" and flow.asking == "undo"
    assert "Undo the last step?" in asked.prompt
    (yes,) = hear(bingo_recognizer, read_wav(espeak(audio, "yes")))
    done = flow.hear(yes)
    assert isinstance(done, Passed) and done.control == "undo" and flow.asking is None
    assert isinstance(flow.type("undo"), Passed)


# --- the counts, on decoded speech ---------------------------------------------------------


def test_spoken_commands_are_carried_out_and_chatter_does_nothing(bingo, bingo_recognizer, audio):
    """Every Bingo phrase (aimed at John where it takes a player) said by an American voice is
    carried out right after confirmation with no "no"; chatter proposes nothing and no control
    word acts."""
    said = []
    for behavior in bingo.repertoire().behaviors:
        target = "p2" if behavior.target == "user" else None
        suffix = " john" if target else ""
        said.append((behavior.phrases[0] + suffix, Command(behavior=behavior.name, target=target)))
    espeak_all(audio, [(s, "en-us", 150) for s, _ in said])
    espeak_all(audio, [(s, "en-us", 150) for s in OTHER_SENTENCES])
    grammar = bingo_recognizer.grammar
    for sentence, command in said:
        results = hear(bingo_recognizer, read_wav(espeak(audio, sentence)))
        outcome = answer_as_staff(ConfirmationFlow(grammar), results, command)
        assert outcome.right and outcome.wrong == 0, (sentence, results)
        assert outcome.declined == 0, (sentence, results)
    for sentence in OTHER_SENTENCES:
        results = hear(bingo_recognizer, read_wav(espeak(audio, sentence)))
        outcome = answer_as_staff(ConfirmationFlow(grammar), results, None)
        assert outcome.wrong == 0 and outcome.proposals == 0, (sentence, results)
