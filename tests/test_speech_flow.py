"""The confirmation step as a whole: what is carried out after staff answer yes or no.

A command is only *proposed*, and staff confirm it, so the recognizer proposes a command on
less confidence than it needs to act on a control word ("undo", "pause", "new game" act at
once; "yes" sends whatever waits). :func:`~facilitator.speech.confirm.answer_as_staff` plays
results through a real :class:`~facilitator.speech.ConfirmationFlow` as a staff member answers
it, and counts what was carried out, the "no"s said and the wrong actions: first on results
made by hand, then on espeak-ng speech decoded by PocketSphinx through the live listener.
"""

import pytest
from test_speech_grammar import PLAYERS, SMALL
from test_speech_recognizer import OTHER_SENTENCES, espeak, espeak_all, hear

from facilitator.models import Command
from facilitator.speech import CommandGrammar, ConfirmationFlow
from facilitator.speech.audio import read_wav
from facilitator.speech.confidence import load_model
from facilitator.speech.confirm import Outcome, answer_as_staff
from facilitator.speech.recognizer import CommandRecognizer, RecognizerSettings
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


def test_a_control_word_heard_in_chatter_is_a_wrong_action():
    """A proposal waits for staff; "undo" and "pause" act at once, so chatter taken for one
    is carried out with nobody asked."""
    outcome = staff(result("undo", control="undo"), result("pause", control="pause"), said=None)
    assert outcome.acted == ("undo", "pause") and outcome.wrong == 2
    assert outcome.proposals == 0
    said = staff(result("undo", control="undo"), said="undo")
    assert said.right and said.wrong == 0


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


def test_the_shipped_model_asks_at_least_as_much_of_a_control_word_as_of_a_proposal():
    """Each control word that acts at once has its own threshold, none below the proposal's;
    "yes" and "no" answer a proposal and are held to the proposal threshold."""
    model = load_model()
    assert set(model.control_thresholds) == {"undo", "pause", "resume", "new_game"}
    assert all(model.threshold <= t < 1 for t in model.control_thresholds.values())
    assert max(model.control_thresholds.values()) > model.threshold
    for control, needed in model.control_thresholds.items():
        assert model.needed_by(control) == needed


@pytest.fixture(scope="module")
def bingo_recognizer(bingo):
    return CommandRecognizer(bingo.repertoire(), PLAYERS)


@pytest.fixture(scope="module")
def audio(tmp_path_factory):
    return tmp_path_factory.mktemp("speech_flow")


def test_a_control_word_that_acts_needs_its_own_threshold(bingo, audio):
    """With the threshold of the words that act at once above any confidence, a spoken
    "undo" is not understood, while a spoken command and a "yes" (which answers a proposal,
    and is held to the proposal threshold) still are."""
    strict = RecognizerSettings(control_confidence=1.0)
    recognizer = CommandRecognizer(bingo.repertoire(), PLAYERS, settings=strict)
    aimed = next(b for b in bingo.repertoire().behaviors if b.target == "user")
    command = f"{aimed.phrases[0]} john"
    espeak_all(audio, [(s, "en-us", 150) for s in (command, "yes", "undo")])
    (heard,) = hear(recognizer, read_wav(espeak(audio, command)))
    assert heard.command == Command(behavior=aimed.name, target="p2")
    (yes,) = hear(recognizer, read_wav(espeak(audio, "yes")))
    assert yes.control == "yes"
    (undo,) = hear(recognizer, read_wav(espeak(audio, "undo")))
    assert undo.text == "undo" and undo.control is None and not undo.understood
    assert recognizer.min_confidence <= undo.confidence < 1.0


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
