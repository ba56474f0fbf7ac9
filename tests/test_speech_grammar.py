"""The spoken-command grammar, pronunciations and the propose → yes/no flow (no audio here).

The grammar is built from whatever repertoire it is given: these tests use the repertoires of
the plugin guide's sing-along, of each installed activity and a small made-up one, and check
the sentences, their meanings, the JSGF text, the errors that name the word and behavior at
fault, and every path of the confirmation flow.
"""

import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import Behavior, Command, Display, Gesture, Repertoire
from facilitator.speech import CONTROL_PHRASES, CommandGrammar, ConfirmationFlow, Player
from facilitator.speech.confirm import (
    FLOW_EVENT,
    Accepted,
    Asked,
    Declined,
    Dropped,
    NothingWaiting,
    NotUnderstood,
    Passed,
    Proposed,
)
from facilitator.speech.grammar import words_of
from facilitator.speech.pronounce import check_phones, espeak_phones, ipa_to_phones, resolve
from facilitator.speech.results import SpeechResult

PLAYERS = (
    Player(id="p1", name="Mary Smith", seat=0),
    Player(id="p2", name="John", seat=1),
    Player(id="p3", name="Siobhan", seat=2),
)


def behavior(name: str, *phrases: str, target: str = "none") -> Behavior:
    """A behavior with nothing but a name, phrases and a target kind."""
    return Behavior(
        name=name,
        title=name.replace("_", " ").title(),
        phrases=phrases,
        speech="…",
        gesture=Gesture(name="none", keyframes=()),
        display=Display(text=""),
        target=target,
    )


SMALL = Repertoire(
    behaviors=(
        behavior("ask_question", "ask a question", "next question"),
        behavior("hint", "give a hint", target="user"),
    )
)


def every_phrase_is_a_sentence_with_its_meaning(repertoire: Repertoire) -> None:
    """Each phrase alone, or followed by a player's name or seat, means its behavior."""
    grammar = CommandGrammar(repertoire, PLAYERS)
    assert any(b.target == "user" for b in repertoire.behaviors), "no phrase takes a player"
    for b in repertoire.behaviors:
        for phrase in b.phrases:
            if b.target == "none":
                assert grammar.interpret(phrase).command == Command(behavior=b.name)
            else:
                assert grammar.interpret(phrase) is None  # needs a player
                said = f"{phrase} john"
                assert grammar.interpret(said).command == Command(behavior=b.name, target="p2")
                said = f"{phrase} player three"
                assert grammar.interpret(said).command == Command(behavior=b.name, target="p3")
    for control, phrases in CONTROL_PHRASES.items():
        for phrase in phrases:
            assert grammar.interpret(phrase).control == control


def test_every_phrase_of_the_sing_along_is_a_sentence_with_its_meaning(singalong):
    every_phrase_is_a_sentence_with_its_meaning(singalong.repertoire())


def test_every_phrase_of_each_installed_activity_is_a_sentence_with_its_meaning(
    installed_activity,
):
    every_phrase_is_a_sentence_with_its_meaning(installed_activity.repertoire())


def test_players_are_named_by_full_name_first_name_or_seat():
    grammar = CommandGrammar(SMALL, PLAYERS)
    for said in ("give a hint mary smith", "give a hint mary", "give a hint player one"):
        assert grammar.interpret(said).command == Command(behavior="hint", target="p1")
    assert grammar.interpret("Give a hint, Mary!").command.target == "p1"
    assert grammar.interpret("give a hint smith") is None
    assert grammar.interpret("give a hint player four") is None


def test_a_first_name_two_players_share_names_neither():
    players = (Player(id="a", name="Mary Smith", seat=0), Player(id="b", name="Mary Jones", seat=1))
    grammar = CommandGrammar(SMALL, players)
    assert grammar.interpret("give a hint mary") is None
    assert grammar.interpret("give a hint mary jones").command.target == "b"
    assert grammar.interpret("give a hint player one").command.target == "a"


def test_the_jsgf_holds_every_behavior_the_players_and_the_control_words():
    text = CommandGrammar(SMALL, PLAYERS).jsgf()
    assert text.startswith("#JSGF V1.0;")
    assert "public <utterance> = <command> | <control>;" in text
    assert "<b_ask_question> = ask a question | next question;" in text
    assert "<b_hint> = (give a hint) <player>;" in text
    assert "player three" in text and "siobhan" in text
    assert "new game" in text


def test_without_players_a_behavior_aimed_at_one_cannot_be_said():
    grammar = CommandGrammar(SMALL)
    assert "<b_hint>" not in grammar.jsgf()
    assert grammar.interpret("ask a question").command.behavior == "ask_question"


def test_a_phrase_that_repeats_a_control_word_is_refused_naming_the_behavior():
    clash = Repertoire(behaviors=(behavior("stop_game", "pause"),))
    with pytest.raises(FacilitatorError) as caught:
        CommandGrammar(clash)
    assert "behavior 'stop_game'" in str(caught.value)
    assert "control word 'pause'" in str(caught.value)


def test_a_phrase_with_digits_is_refused_with_what_to_do():
    with pytest.raises(FacilitatorError, match=r"behavior 'call'.*'b12'.*write numbers as words"):
        CommandGrammar(Repertoire(behaviors=(behavior("call", "call b12"),)))


def test_prefixes_are_known_so_the_listener_waits_for_the_rest():
    grammar = CommandGrammar(SMALL, PLAYERS)
    assert grammar.extendable("give a hint")
    assert grammar.extendable("give a hint mary")  # … smith
    assert not grammar.extendable("next question")


def test_words_are_plain_lower_case_letters():
    assert words_of("  Zoë-Anne, O'Neil!  ") == ("zoe", "anne", "o'neil")


# --- pronunciations ------------------------------------------------------------------------


def test_a_word_missing_from_the_dictionary_is_an_error_naming_it_and_its_behavior():
    grammar = CommandGrammar(Repertoire(behaviors=(behavior("dance", "do the zorblat"),)))
    known = {"do": "D UW", "the": "DH AH"}
    with pytest.raises(FacilitatorError) as caught:
        resolve(grammar.sources, known.get, guess=None)
    message = str(caught.value)
    assert "'zorblat'" in message and "behavior 'dance'" in message and "--pronounce" in message
    assert "\n" not in message


def test_a_missing_player_name_is_an_error_naming_the_player():
    grammar = CommandGrammar(SMALL, PLAYERS)
    known = dict.fromkeys(w for w in grammar.words if w != "siobhan")
    known = {w: "AH" for w in known}
    with pytest.raises(FacilitatorError, match=r"player 'Siobhan'.*'siobhan'"):
        resolve(grammar.sources, known.get, guess=None)


def test_given_pronunciations_win_and_are_checked():
    grammar = CommandGrammar(SMALL, PLAYERS)
    extra = resolve(grammar.sources, lambda w: "AH", given={"Siobhan": "sh ah v  ao n"}, guess=None)
    assert extra == {"siobhan": "SH AH V AO N"}
    with pytest.raises(FacilitatorError, match="unknown phones QX"):
        check_phones("siobhan", "SH QX N")


def test_espeak_works_out_a_name_the_dictionary_lacks():
    phones = espeak_phones("siobhan")
    assert phones is not None
    assert check_phones("siobhan", phones) == phones
    assert phones.split()[0] == "S" or phones.split()[0] == "SH"


def test_ipa_symbols_map_to_the_model_phones():
    assert ipa_to_phones("dʒˈoʊk") == "JH OW K"
    assert ipa_to_phones("θɹˈiː") == "TH R IY"
    assert ipa_to_phones("qʘ") is None


# --- the confirmation flow -----------------------------------------------------------------


def heard(text: str, command: Command | None = None, control: str | None = None) -> SpeechResult:
    """A recognizer result as the flow receives it."""
    return SpeechResult(text=text, command=command, control=control, confidence=0.9, decode_ms=1)


def test_a_spoken_command_waits_for_yes_before_it_is_sent():
    flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
    hint = Command(behavior="hint", target="p2")
    event = flow.hear(heard("give a hint john", hint))
    assert isinstance(event, Proposed) and event.command == hint
    assert "Hint → John" in event.prompt and "yes / no" in event.prompt
    assert flow.pending == hint
    event = flow.hear(heard("yes", control="yes"))
    assert isinstance(event, Accepted) and event.command == hint
    assert flow.pending is None


def test_no_drops_the_waiting_command_and_a_new_one_replaces_it():
    flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
    first = Command(behavior="ask_question")
    second = Command(behavior="hint", target="p1")
    flow.hear(heard("next question", first))
    event = flow.hear(heard("give a hint mary", second))
    assert isinstance(event, Proposed) and event.replaced == first
    event = flow.type("no")
    assert isinstance(event, Dropped) and event.command == second
    assert isinstance(flow.answer(True), NothingWaiting)


def test_chatter_leaves_the_waiting_command_waiting():
    flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
    flow.type("next question")
    event = flow.hear(heard("what a day"))
    assert isinstance(event, NotUnderstood) and "what a day" in event.prompt
    assert flow.pending == Command(behavior="ask_question")
    assert isinstance(flow.type("y"), Accepted)


def test_undo_withdraws_a_waiting_command_else_it_is_passed_on():
    flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
    flow.type("ask a question")
    assert isinstance(flow.type("undo"), Dropped)
    event = flow.type("undo")
    assert isinstance(event, Passed) and event.control == "undo"
    assert flow.type("new game").control == "new_game"
    assert isinstance(flow.type("dance please"), NotUnderstood)


def test_a_spoken_control_word_is_asked_and_a_new_proposal_replaces_it():
    """Heard, "new game" waits for yes or no as a command does (a word heard in chatter then
    costs a "no"); "no" or "undo" turn it down, and a command heard meanwhile takes its
    place; with a command waiting, a spoken "undo" withdraws the command."""
    flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
    event = flow.hear(heard("new game", control="new_game"))
    assert isinstance(event, Asked) and "Start a new game?" in event.prompt
    assert isinstance(flow.hear(heard("no", control="no")), Declined) and flow.asking is None
    flow.hear(heard("pause", control="pause"))
    assert isinstance(flow.hear(heard("undo", control="undo")), Declined)
    flow.hear(heard("resume", control="resume"))
    event = flow.hear(heard("next question", Command(behavior="ask_question")))
    assert isinstance(event, Proposed) and flow.asking is None
    assert isinstance(flow.hear(heard("undo", control="undo")), Dropped)
    flow.type("next question")
    event = flow.hear(heard("new game", control="new_game"))  # asked, in the command's place
    assert isinstance(event, Asked) and flow.pending is None and flow.asking == "new_game"
    event = flow.hear(heard("pause", control="pause"))
    assert isinstance(flow.answer(True), Passed) and flow.answer(True).kind == "nothing_waiting"
    assert FLOW_EVENT.validate_json(FLOW_EVENT.dump_json(event)) == event


def test_flow_events_round_trip_through_json():
    flow = ConfirmationFlow(CommandGrammar(SMALL, PLAYERS))
    event = flow.type("give a hint player two")
    assert FLOW_EVENT.validate_json(FLOW_EVENT.dump_json(event)) == event


def test_a_number_in_a_players_name_is_said_as_a_word():
    """Default names such as "Singer 2" are said "singer two"; a number beyond the number
    words is one clear error saying to write it as words."""
    singers = (Player(id="a", name="Singer 1", seat=0), Player(id="b", name="Singer 2", seat=1))
    grammar = CommandGrammar(SMALL, singers)
    assert grammar.interpret("give a hint singer two").command == Command(
        behavior="hint", target="b"
    )
    assert grammar.interpret("give a hint singer") is None  # a first name both share
    with pytest.raises(FacilitatorError) as caught:
        CommandGrammar(SMALL, (Player(id="a", name="Table 40", seat=0),))
    assert "'40'" in str(caught.value) and "write numbers as words" in str(caught.value)
