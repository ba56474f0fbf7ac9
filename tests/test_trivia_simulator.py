"""The Trivia simulator: deterministic games, coverage games, checked commands, speech."""

from collections import Counter

import pytest

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.errors import FacilitatorError
from facilitator.models import Command, Step
from facilitator.simulation import TIMEOUT
from facilitator.speech import CommandGrammar, Player
from facilitator_trivia import behaviors as b
from facilitator_trivia.simulator import TriviaSimulator
from facilitator_trivia.world import TriviaObservation, TriviaWorld


def seen(step: Step) -> TriviaObservation:
    """A step's observation, as the Trivia observation it is."""
    assert isinstance(step.observation, TriviaObservation)
    return step.observation


def rows_reached(activity, trajectory) -> set:
    return {(activity.label(s.observation), s.command.behavior) for s in trajectory.steps}


def test_the_same_seed_gives_the_same_game_and_another_seed_another(trivia) -> None:
    play = [demonstrate(trivia, ScriptedDemonstrator(trivia), seed=s, players=4) for s in (5, 5, 6)]
    assert play[0].steps == play[1].steps
    assert play[0].steps != play[2].steps


def test_the_game_does_not_depend_on_what_the_robot_does(trivia) -> None:
    # A demonstrator making mistakes meets the same questions and team answers.
    sloppy = ScriptedDemonstrator(trivia, seed=3, mistake_rate=0.3)
    a = demonstrate(trivia, sloppy, seed=9, players=4)
    b_ = demonstrate(trivia, ScriptedDemonstrator(trivia), seed=9, players=4)
    questions = {seen(s).question for s in a.steps} - {""}
    assert questions <= {seen(s).question for s in b_.steps}


@pytest.mark.parametrize("seed", range(4))
def test_a_coverage_game_reaches_every_row_of_table_one(trivia, seed) -> None:
    game = demonstrate(trivia, ScriptedDemonstrator(trivia), seed=seed, players=4, coverage=True)
    expected = {(r.label, r.expected_behavior) for r in trivia.table_rows()}
    assert rows_reached(trivia, game) == expected
    from facilitator_trivia.instructed import TABLE

    assert TABLE.never_held(seen(s) for s in game.steps) == ()


def test_three_random_games_show_every_help_situation(trivia) -> None:
    behaviors: Counter[str] = Counter()
    for seed in range(3):
        game = demonstrate(trivia, ScriptedDemonstrator(trivia), seed=seed, players=4)
        behaviors.update(s.command.behavior for s in game.steps)
    for help_behavior in (b.GIVE_HINT, b.REMIND_TEAM, b.ASK_SHOW_CARD, b.NAVIGATE_TO_TEAM):
        assert behaviors[help_behavior] >= 2, help_behavior


@pytest.mark.parametrize("players", [1, 2, 6, 8])
def test_games_of_any_size_end(trivia, players) -> None:
    game = demonstrate(trivia, ScriptedDemonstrator(trivia), seed=2, players=players)
    assert game.steps[-1].command.behavior == b.CLOSE_GAME
    assert len(game.steps[-1].observation.users) == players


def test_commands_are_checked_and_speech_is_filled_in() -> None:
    sim = TriviaSimulator()
    sim.reset(seed=1, players=3)
    with pytest.raises(FacilitatorError, match="needs a target player"):
        sim.apply(Command(behavior=b.PRAISE_TEAM))
    with pytest.raises(FacilitatorError, match="takes no target"):
        sim.apply(Command(behavior=b.ASK_QUESTION, target="t1"))
    with pytest.raises(FacilitatorError, match="unknown behavior"):
        sim.apply(Command(behavior="call_number"))
    asked = sim.apply(Command(behavior=b.ASK_QUESTION))
    said = asked.events[0].text
    assert isinstance(asked.observation, TriviaObservation)
    question = asked.observation.question
    assert said.startswith("Question 1 of 6: ") and question in said and "; or D, " in said
    assert "{" not in said
    hint = sim.apply(Command(behavior=b.GIVE_HINT, target="t2")).events[0].text
    assert hint.startswith("Here is a hint for you, Tulips: ")
    assert isinstance(sim.world, TriviaWorld)


def test_a_looping_policy_is_stopped_at_the_step_cap() -> None:
    sim = TriviaSimulator()
    sim.reset(seed=0, players=2)
    result = None
    for _ in range(sim.max_steps):
        result = sim.apply(Command(behavior=b.GIVE_TIME))
        if result.done:
            break
    assert result is not None and result.done
    assert result.events[-1].kind == TIMEOUT


def test_answers_are_seen_from_the_front_and_hidden_cards_are_occluded(trivia) -> None:
    game = demonstrate(trivia, ScriptedDemonstrator(trivia), seed=1, players=4, coverage=True)
    for step in game.steps:
        o = seen(step)
        for user, letter in zip(o.users, o.answers, strict=True):
            assert (letter is not None) == (user.activity_state == "answered")
            if not o.question_open:
                assert user.activity_state in ("answered", "waiting")


def test_phrases_differ_from_bingos_and_each_other_and_are_sentences(bingo) -> None:
    trivia_phrases = [p for behavior in b.REPERTOIRE.behaviors for p in behavior.phrases]
    bingo = bingo.repertoire()
    bingo_phrases = {p for behavior in bingo.behaviors for p in behavior.phrases}
    assert len(b.REPERTOIRE.behaviors) >= 10
    assert len(set(trivia_phrases)) == len(trivia_phrases)
    assert not set(trivia_phrases) & bingo_phrases
    # No phrase starts another, so a command is never cut short while being said.
    for p in trivia_phrases:
        assert not [q for q in trivia_phrases if q != p and q.startswith(p + " ")], p
    teams = (Player(id="t1", name="Roses", seat=0), Player(id="t2", name="Tulips", seat=1))
    grammar = CommandGrammar(b.REPERTOIRE, teams)
    for behavior in b.REPERTOIRE.behaviors:
        for phrase in behavior.phrases:
            said = phrase if behavior.target == "none" else f"{phrase} tulips"
            meaning = grammar.interpret(said)
            assert meaning is not None and meaning.command is not None
            assert meaning.command.behavior == behavior.name
