"""The robot's Bingo repertoire: the eleven primitive behaviors of the paper's Table I.

Each behavior has the phrases a demonstrator may say (a behavior that takes a target is said
with the player after the phrase: "go to Mary", "go to player three"), what the robot says,
a gesture as joint keyframes in radians, and what its chest screen shows.
"""

from facilitator.models import Behavior, Display, Gesture, Repertoire

GREETING = "greeting"
JOKE = "joke"
CALL_NUMBER = "call_number"
CELEBRATE = "celebrate"
REMOVE_MARKERS = "remove_markers"
MARK_NUMBERS = "mark_numbers"
ENCOURAGE = "encourage"
MOVE_CARD_CLOSER = "move_card_closer"
NAVIGATE_TO_USER = "navigate_to_user"
NAVIGATE_TO_FRONT = "navigate_to_front"
VALEDICTION = "valediction"

#: The behaviors given while the robot is beside a player who asked for help.
HELP_BEHAVIORS = (CELEBRATE, REMOVE_MARKERS, MARK_NUMBERS, ENCOURAGE, MOVE_CARD_CLOSER)

_REST = {"head_tilt": 0.0, "head_pan": 0.0, "r_shoulder": 0.0, "l_shoulder": 0.0}


def _gesture(name: str, *poses: dict[str, float]) -> Gesture:
    """A gesture that starts and ends at rest and passes through ``poses`` evenly in time."""
    return Gesture.through(name, *poses, rest=_REST)


REPERTOIRE = Repertoire(
    behaviors=(
        Behavior(
            name=GREETING,
            title="Greeting",
            phrases=("greeting", "say hello", "welcome everyone"),
            speech="Hello everyone, welcome to Bingo! Let's have some fun together.",
            gesture=_gesture(
                "wave", {"r_shoulder": 2.4, "r_elbow": 0.5}, {"r_shoulder": 2.4, "r_elbow": -0.5}
            ),
            display=Display(text="Welcome to Bingo!", image="wave"),
            description="Welcome the players at the start of the game.",
        ),
        Behavior(
            name=JOKE,
            title="Joke",
            phrases=("tell a joke", "joke"),
            speech="{joke}",
            gesture=_gesture("shrug", {"r_shoulder": 0.6, "l_shoulder": 0.6, "head_tilt": 0.2}),
            display=Display(text="Ha ha!", image="smile"),
            description="Keep the mood light between calls.",
        ),
        Behavior(
            name=CALL_NUMBER,
            title="Call Bingo number",
            phrases=("call a number", "next number", "call number"),
            speech="The next number is {call}.",
            gesture=_gesture("present", {"r_shoulder": 1.2, "head_tilt": -0.1}),
            display=Display(text="{call}", image="ball"),
            description="Draw the next number and call it out.",
        ),
        Behavior(
            name=CELEBRATE,
            title="Celebrate",
            phrases=("celebrate", "well done bingo"),
            speech="Congratulations {target}, that's Bingo! Well done!",
            gesture=_gesture(
                "cheer",
                {"r_shoulder": 2.8, "l_shoulder": 2.8},
                {"r_shoulder": 2.2, "l_shoulder": 2.2},
            ),
            display=Display(text="BINGO!", image="stars"),
            target="user",
            description="Confirm a winning card and celebrate with the player.",
        ),
        Behavior(
            name=REMOVE_MARKERS,
            title="Request to remove markers from numbers that have not been called",
            phrases=("remove markers", "remove the wrong markers"),
            speech="{target}, some of your markers are on numbers I haven't called yet. "
            "Could you take those off, please?",
            gesture=_gesture("point_card", {"r_shoulder": 0.9, "head_tilt": -0.4}),
            display=Display(text="Please remove markers from numbers not called yet", image="card"),
            target="user",
            description="Ask the player to take markers off numbers that were not called.",
        ),
        Behavior(
            name=MARK_NUMBERS,
            title="Request to mark numbers that have been called",
            phrases=("mark numbers", "mark the called numbers"),
            speech="{target}, a few numbers I called are on your card. Let's mark them together.",
            gesture=_gesture("point_card", {"r_shoulder": 0.9, "head_tilt": -0.4}),
            display=Display(text="Please mark these called numbers", image="card"),
            target="user",
            description="Ask the player to mark called numbers they missed.",
        ),
        Behavior(
            name=ENCOURAGE,
            title="Encourage user to keep up the good work",
            phrases=("encourage", "keep up the good work"),
            speech="Your card looks perfect, {target}. Keep up the good work!",
            gesture=_gesture("thumbs_up", {"r_shoulder": 1.5, "r_elbow": 1.2}),
            display=Display(text="Keep up the good work!", image="thumbs_up"),
            target="user",
            description="Tell the player their card is right so far.",
        ),
        Behavior(
            name=MOVE_CARD_CLOSER,
            title="Request to move card closer to robot",
            phrases=("move card closer", "bring the card closer"),
            speech="{target}, I can't see your card. Could you move it a little closer to me?",
            gesture=_gesture(
                "beckon", {"r_shoulder": 1.0, "r_elbow": 1.4}, {"r_shoulder": 1.0, "r_elbow": 0.6}
            ),
            display=Display(text="Please move your card closer", image="card"),
            target="user",
            description="Ask the player to bring their card into the robot's view.",
        ),
        Behavior(
            name=NAVIGATE_TO_USER,
            title="Navigate to user",
            phrases=("go to", "navigate to"),
            speech="I'm coming over, {target}.",
            gesture=_gesture("look", {"head_pan": 0.5}),
            display=Display(text="On my way to {target}"),
            target="user",
            description="Drive to a player who asked for help.",
        ),
        Behavior(
            name=NAVIGATE_TO_FRONT,
            title="Navigate to front of room",
            phrases=("go to the front", "back to the front"),
            speech="I'll head back to the front now.",
            gesture=_gesture("look", {"head_pan": -0.5}),
            display=Display(text="Back to the front"),
            description="Drive back to the front of the room.",
        ),
        Behavior(
            name=VALEDICTION,
            title="Valediction",
            phrases=("say goodbye", "goodbye everyone"),
            speech="Thank you all for playing Bingo with me today. Goodbye!",
            gesture=_gesture(
                "wave", {"r_shoulder": 2.4, "r_elbow": 0.5}, {"r_shoulder": 2.4, "r_elbow": -0.5}
            ),
            display=Display(text="Thanks for playing!", image="wave"),
            description="Thank the players and close the game.",
        ),
    )
)
