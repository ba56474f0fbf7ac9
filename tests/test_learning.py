"""The learner, the policy and its JSON file.

Demonstrations come from the sing-along of the plugin guide, so these tests need no activity
plugin; only the tests of Bingo's own rules and words use Bingo.
"""

import json
import math

import numpy as np
import pytest

from facilitator.c45 import C45
from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.errors import DataFileError, FacilitatorError
from facilitator.learning import DecisionTreeLearner, learn
from facilitator.models import Command
from facilitator.policy import Policy
from facilitator.tree import summarise_leaves

NAN = math.nan


@pytest.fixture(scope="module")
def games(singalong):
    demonstrator = ScriptedDemonstrator(singalong, name="Tess", seed=4)
    return [demonstrate(singalong, demonstrator, seed=40 + g, players=4) for g in range(4)]


@pytest.fixture(scope="module")
def bingo_games(bingo):
    demonstrator = ScriptedDemonstrator(bingo, name="Tess", seed=4)
    return [demonstrate(bingo, demonstrator, seed=40 + g, players=4) for g in range(4)]


# The sing-along's features are flags; Bingo's counts also give the learners thresholds.
BOTH = [
    pytest.param("singalong", "games", id="singalong"),
    pytest.param("bingo", "bingo_games", marks=pytest.mark.activity("bingo"), id="bingo"),
]


def fit_c45(rows, labels, thin, **kw):
    nodes, classes = C45(thin=thin, **kw).fit(rows, labels)
    return summarise_leaves(*nodes, classes, rows, labels)


def test_c45_learns_a_threshold_and_a_flag() -> None:
    rows = [[float(c), float(f)] for c in range(10) for f in (0, 1)]
    labels = ["flagged" if f else ("high" if c >= 6 else "low") for c, f in rows]
    tree = fit_c45(rows, labels, thin=[True, False])
    for (c, f), label in zip(rows, labels, strict=True):
        assert tree.majority(tree.leaf([c, f]))[0] == label
    assert tree.majority(tree.leaf([7.5, 0.0]))[0] == "high"


def test_a_single_odd_step_cannot_carve_out_an_interval_of_a_count() -> None:
    rows = [[float(c)] for c in range(12)]
    labels = ["call"] * 12
    labels[5] = "joke"  # one wrong demonstrated step in the middle of the range
    tree = fit_c45(rows, labels, thin=[True], confidence=None)
    assert {tree.majority(tree.leaf(r))[0] for r in rows} == {"call"}
    # A flag may set apart one step: a situation that occurs once is still learned.
    rows = [[0.0]] * 11 + [[1.0]]
    labels = ["call"] * 11 + ["greet"]
    tree = fit_c45(rows, labels, thin=[False], confidence=None)
    assert tree.majority(tree.leaf([1.0]))[0] == "greet"


def test_unknown_values_follow_the_branch_they_fit() -> None:
    rows = [[NAN, 0.0]] * 6 + [[1.0, 0.0]] * 3 + [[0.0, 0.0]] * 3
    labels = ["front"] * 6 + ["help"] * 3 + ["leave"] * 3
    tree = fit_c45(rows, labels, thin=[False, False])
    assert tree.majority(tree.leaf([NAN, 0.0]))[0] == "front"
    assert tree.majority(tree.leaf([1.0, 0.0]))[0] == "help"
    assert tree.majority(tree.leaf([0.0, 0.0]))[0] == "leave"


@pytest.mark.parametrize(("name", "demonstrated"), BOTH)
def test_tree_walk_matches_scikit_learn(name, demonstrated, request) -> None:
    from sklearn.tree import DecisionTreeClassifier

    activity, games = request.getfixturevalue(name), request.getfixturevalue(demonstrated)
    extractor = activity.extractor()
    rows = [extractor.extract(s.observation) for g in games for s in g.steps]
    labels = [s.command.behavior for g in games for s in g.steps]
    policy = learn(games, activity, algorithm="cart", min_count_support=0, pruning=0.0)
    fitted = DecisionTreeClassifier(criterion="entropy", random_state=0).fit(
        np.asarray(rows), labels
    )
    predicted = fitted.predict(np.asarray(rows))
    observations = [s.observation for g in games for s in g.steps]
    ours = [policy.decide(o).command.behavior for o in observations]
    assert ours == list(predicted)


@pytest.mark.parametrize("algorithm", ["c45", "cart"])
@pytest.mark.parametrize(("name", "demonstrated"), BOTH)
def test_policy_reproduces_the_demonstrations(name, demonstrated, algorithm, request) -> None:
    activity, games = request.getfixturevalue(name), request.getfixturevalue(demonstrated)
    policy = learn(games, activity, algorithm=algorithm)
    for game in games:
        for step in game.steps:
            assert policy.decide(step.observation).command == step.command


def test_policy_round_trips_through_json(singalong, games, tmp_path) -> None:
    policy = learn(games, singalong)
    path = tmp_path / "policy.json"
    policy.save(path)
    raw = json.loads(path.read_text())
    assert raw["format"] == "facilitator.policy" and raw["version"] == 1
    assert raw["activity"] == "singalong" and raw["schema_digest"] == singalong.extractor().digest
    loaded = Policy.load(path, singalong)
    for step in games[0].steps:
        assert loaded.decide(step.observation) == policy.decide(step.observation)
    assert loaded.rules() == policy.rules()


def test_policy_refuses_another_schema_or_activity(singalong, games, tmp_path) -> None:
    path = tmp_path / "policy.json"
    learn(games, singalong).save(path)
    raw = json.loads(path.read_text())
    raw["schema_digest"] = "0123456789abcdef"
    path.write_text(json.dumps(raw))
    with pytest.raises(DataFileError, match="feature schema 0123456789abcdef"):
        Policy.load(path, singalong)
    raw["activity"] = "chess"
    path.write_text(json.dumps(raw))
    with pytest.raises(DataFileError, match="for activity 'chess', not 'singalong'"):
        Policy.load(path, singalong)
    path.write_text('{"format": "facilitator.policy", "activity": "singalong", "version": 1}')
    with pytest.raises(DataFileError, match=r"policy\.json: \w+"):
        Policy.load(path, singalong)
    with pytest.raises(DataFileError, match="no such policy file"):
        Policy.load(tmp_path / "missing.json", singalong)


def test_decisions_report_support_and_unseen_situations(singalong, games) -> None:
    policy = learn(games[:1], singalong)
    start = games[0].steps[0].observation
    decision = policy.decide(start)
    assert decision.command == Command(behavior="welcome")
    assert decision.support >= 1 and decision.purity == 1.0 and not decision.unseen
    # Not welcomed yet with the song over: the welcome rule only ever saw a song to come.
    odd = start.model_copy(update={"sung": start.verses})
    assert policy.decide(odd).unseen and policy.decide(odd).unsure


def test_rules_speak_plain_words_with_targets(singalong, games) -> None:
    rules = learn(games, singalong).rules()
    text = "\n".join(rules)
    assert len(rules) == len(singalong.repertoire().behaviors)
    # Sentences, in the order of the repertoire (which follows a game): welcome first.
    assert text.startswith("Rule 1: Welcome\n  When the robot has not welcomed everyone.")
    assert "Rule 4: Cheer up\n  When the singer beside the robot asks." in text
    assert "When the robot is at the front and a singer it is not beside asks." in text
    assert "Aimed at the player if their place in the queue of requests" in text
    assert "(1 = waited longest) is at most 1." in text
    assert ": yes" not in text and ": no" not in text


def test_bingo_s_rules_read_its_counts_and_its_cards(bingo, bingo_games) -> None:
    rules = learn(bingo_games, bingo).rules()
    text = "\n".join(rules)
    assert len(rules) >= 11 and "Celebrate" in text
    assert "When the card beside the robot shows bingo." in text
    assert "there are at least 15 numbers called since the last joke" in text
    heads = [line for line in text.splitlines() if line.startswith("Rule ")]
    assert heads[0] == "Rule 1: Greeting" and heads[-1].endswith(": Valediction")


def test_learner_follows_estimator_conventions_and_checks_its_input(singalong, games) -> None:
    learner = DecisionTreeLearner(confidence=0.5)
    assert learner.get_params()["confidence"] == 0.5
    assert learner.set_params(min_count_support=3) is learner
    assert learner.fit(games, singalong) is learner and isinstance(learner.policy_, Policy)
    assert learner.policy_.document.training.learner["min_count_support"] == 3
    with pytest.raises(FacilitatorError, match="no demonstrated steps"):
        learn([], singalong)
    bad = games[0].model_copy(
        update={
            "steps": (games[0].steps[0].model_copy(update={"command": Command(behavior="dance")}),)
        }
    )
    with pytest.raises(FacilitatorError, match="does not know: dance"):
        learn([bad], singalong)


def test_a_known_versus_unknown_split_survives_json(tmp_path) -> None:
    rows = [[NAN]] * 3 + [[1.0]] * 3
    tree = fit_c45(rows, ["front"] * 3 + ["beside"] * 3, thin=[False])
    again = type(tree).model_validate_json(tree.model_dump_json())
    assert json.loads(tree.model_dump_json())["threshold"][0] is not None
    assert again.majority(again.leaf([NAN]))[0] == "front"
    assert again.majority(again.leaf([0.0]))[0] == "beside"


def test_a_policy_from_a_newer_facilitator_asks_for_an_upgrade(singalong, games, tmp_path) -> None:
    path = tmp_path / "policy.json"
    learn(games[:1], singalong).save(path)
    raw = json.loads(path.read_text())
    raw["version"] = 9
    path.write_text(json.dumps(raw))
    with pytest.raises(DataFileError, match=r"newer facilitator.*upgrade"):
        Policy.load(path, singalong)


def test_user_states_are_described_in_the_activity_s_words() -> None:
    from facilitator.features import StateExtractor

    class Singing(StateExtractor):
        features = ()
        user_states = ("singing", "out_of_tune")

        def extract(self, observation):
            return []

    described = {f.name: f.description for f in Singing().user_features}
    assert described["state_singing"] == "they are singing"
    assert described["state_out_of_tune"] == "they are out of tune"


def test_bingo_s_user_states_are_described_in_its_words(bingo) -> None:
    described = {f.description for f in bingo.extractor().user_features}
    assert described >= {"their card shows bingo"}
