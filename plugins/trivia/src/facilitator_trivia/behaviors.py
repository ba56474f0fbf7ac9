"""The robot's Trivia repertoire: fifteen primitive behaviors for a team quiz.

Each behavior has the phrases staff may say for it — chosen to share no phrase with Bingo's
and none with each other, so the recognizer can tell the commands apart (a behavior aimed at
a team is said with the team after the phrase: "give a hint roses", "praise player two") —
what the robot says (a template the simulator fills in: ``{question}``, ``{options}``,
``{hint}``, ``{answer}``, ``{fact}``, ``{scores}``, ``{leader}``, ``{round}``, ``{rounds}``,
``{letter}`` and ``{target}``), a gesture as joint keyframes in radians, and what its chest
screen shows.
"""

from facilitator.models import Behavior, Display, Gesture, Repertoire

GREETING = "greeting"
EXPLAIN_RULES = "explain_rules"
ASK_QUESTION = "ask_question"
GIVE_TIME = "give_time"
GIVE_HINT = "give_hint"
REMIND_TEAM = "remind_team"
ASK_SHOW_CARD = "ask_show_card"
REVEAL_ANSWER = "reveal_answer"
PRAISE_TEAM = "praise_team"
CONSOLE_TEAM = "console_team"
ANNOUNCE_SCORE = "announce_score"
FUN_FACT = "fun_fact"
NAVIGATE_TO_TEAM = "navigate_to_team"
NAVIGATE_TO_FRONT = "navigate_to_front"
CLOSE_GAME = "close_game"

_REST = {"head_tilt": 0.0, "head_pan": 0.0, "r_shoulder": 0.0, "l_shoulder": 0.0}


def _gesture(name: str, *poses: dict[str, float]) -> Gesture:
    """A gesture that starts and ends at rest and passes through ``poses`` evenly in time."""
    return Gesture.through(name, *poses, rest=_REST)


_WAVE = ({"r_shoulder": 2.4, "r_elbow": 0.5}, {"r_shoulder": 2.4, "r_elbow": -0.5})

REPERTOIRE = Repertoire(
    behaviors=(
        Behavior(
            name=GREETING,
            title="Welcome the teams",
            phrases=("greet everyone", "hello teams"),
            speech="Hello everyone, and welcome to Trivia! Today we play in teams.",
            gesture=_gesture("wave", *_WAVE),
            display=Display(text="Welcome to Trivia!", image="wave"),
            description="Welcome the teams at the start of the quiz.",
        ),
        Behavior(
            name=EXPLAIN_RULES,
            title="Explain the rules",
            phrases=("explain the rules", "how we play"),
            speech="Here is how we play. I read a question with four answers, A, B, C and D. "
            "Talk it over with your team, then hold up the card with your letter. "
            "Press your button if you would like a hint. Each right answer scores a point.",
            gesture=_gesture("explain", {"r_shoulder": 1.0, "l_shoulder": 1.0}),
            display=Display(
                text="Hold up A, B, C or D. Press your button for a hint.", image="cards"
            ),
            description="Explain how the teams answer and ask for hints.",
        ),
        Behavior(
            name=ASK_QUESTION,
            title="Ask the next question",
            phrases=("ask a question", "next question"),
            speech="Question {round} of {rounds}: {question} Is it {options}?",
            gesture=_gesture("present", {"r_shoulder": 1.2, "head_tilt": -0.1}),
            display=Display(text="{question}", image="question"),
            description="Read the next multiple-choice question and its four options.",
        ),
        Behavior(
            name=GIVE_TIME,
            title="Give the teams time to think",
            phrases=("more time", "keep thinking"),
            speech="Take your time and talk it over. Hold up your card when you are ready.",
            gesture=_gesture("ponder", {"head_tilt": 0.3, "r_shoulder": 0.4}),
            display=Display(text="Thinking time…", image="clock"),
            description="Wait while the teams discuss the question.",
        ),
        Behavior(
            name=GIVE_HINT,
            title="Give a hint",
            phrases=("give a hint", "hint for"),
            speech="Here is a hint for you, {target}: {hint}",
            gesture=_gesture("lean_in", {"head_tilt": -0.3, "r_shoulder": 0.7}),
            display=Display(text="Hint: {hint}", image="bulb"),
            target="user",
            description="Give a hint to the team beside the robot that asked for one.",
        ),
        Behavior(
            name=REMIND_TEAM,
            title="Tell a team time is up",
            phrases=("time is nearly up", "last call for"),
            speech="{target}, time is nearly up! Hold up your best guess.",
            gesture=_gesture("tap_wrist", {"l_shoulder": 0.8, "r_shoulder": 0.8}),
            display=Display(text="Time is nearly up, {target}!", image="clock"),
            target="user",
            description="Prompt a team that has not answered as time runs out.",
        ),
        Behavior(
            name=ASK_SHOW_CARD,
            title="Ask a team to hold their card up clearly",
            phrases=("hold your card up", "show me the card"),
            speech="{target}, I can't read your card. Could you hold it up so I can see it?",
            gesture=_gesture(
                "beckon", {"r_shoulder": 1.0, "r_elbow": 1.4}, {"r_shoulder": 1.0, "r_elbow": 0.6}
            ),
            display=Display(text="Please hold your card up, {target}", image="card"),
            target="user",
            description="Ask a team whose answer card cannot be read to show it clearly.",
        ),
        Behavior(
            name=REVEAL_ANSWER,
            title="Reveal the answer",
            phrases=("reveal the answer", "show the answer"),
            speech="The answer is {answer}!",
            gesture=_gesture("present", {"r_shoulder": 1.8, "l_shoulder": 0.4}),
            display=Display(text="Answer: {answer}", image="check"),
            description="Close the question and say the right answer.",
        ),
        Behavior(
            name=PRAISE_TEAM,
            title="Praise a team",
            phrases=("praise", "well answered"),
            speech="Well done, {target}! {letter} is right, that's a point for you.",
            gesture=_gesture(
                "cheer",
                {"r_shoulder": 2.8, "l_shoulder": 2.8},
                {"r_shoulder": 2.2, "l_shoulder": 2.2},
            ),
            display=Display(text="Well done, {target}!", image="stars"),
            target="user",
            description="Congratulate a team that answered right.",
        ),
        Behavior(
            name=CONSOLE_TEAM,
            title="Console a team",
            phrases=("hard luck", "better luck next time"),
            speech="Never mind, {target}. That was a hard one — you'll get the next!",
            gesture=_gesture("nod", {"head_tilt": 0.25}, {"head_tilt": -0.1}),
            display=Display(text="Good try, {target}!", image="smile"),
            target="user",
            description="Encourage a team that answered wrong or not at all.",
        ),
        Behavior(
            name=ANNOUNCE_SCORE,
            title="Announce the score",
            phrases=("tell the scores", "read the scores"),
            speech="After round {round}, the score is {scores}. {leader}!",
            gesture=_gesture("present", {"l_shoulder": 1.2}),
            display=Display(text="Score: {scores}", image="board"),
            description="Say every team's score and who leads.",
        ),
        Behavior(
            name=FUN_FACT,
            title="Tell a fun fact",
            phrases=("tell a fun fact", "fun fact"),
            speech="Here's a fun fact: {fact}",
            gesture=_gesture("shrug", {"r_shoulder": 0.6, "l_shoulder": 0.6, "head_tilt": 0.2}),
            display=Display(text="Did you know?", image="bulb"),
            description="Share a fun fact about the last question between rounds.",
        ),
        Behavior(
            name=NAVIGATE_TO_TEAM,
            title="Drive to a team",
            phrases=("drive over to", "visit team"),
            speech="I'm coming over, {target}.",
            gesture=_gesture("look", {"head_pan": 0.5}),
            display=Display(text="On my way to {target}"),
            target="user",
            description="Drive to a team that pressed its button for a hint.",
        ),
        Behavior(
            name=NAVIGATE_TO_FRONT,
            title="Return to the front",
            phrases=("return to the front", "head back"),
            speech="I'll head back to the front now.",
            gesture=_gesture("look", {"head_pan": -0.5}),
            display=Display(text="Back to the front"),
            description="Drive back to the front of the room.",
        ),
        Behavior(
            name=CLOSE_GAME,
            title="Close the game",
            phrases=("close the game", "end the quiz"),
            speech="That was the last question! Final score: {scores}. {leader}! "
            "Thank you all for playing Trivia with me.",
            gesture=_gesture("wave", *_WAVE),
            display=Display(text="Thanks for playing!", image="wave"),
            description="Give the final score, thank the teams and close the game.",
        ),
    )
)
