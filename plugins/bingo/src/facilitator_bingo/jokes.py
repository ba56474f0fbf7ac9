"""Gentle jokes the robot tells between calls, chosen to suit an older audience."""

JOKES = (
    "Why did the Bingo ball blush? It saw the card getting marked!",
    "What do you call a Bingo number that tells jokes? A funny-seven!",
    "I asked the clock to play Bingo. It said it only plays when it has time.",
    "Why don't eggs tell jokes at Bingo? They might crack each other up.",
    "My favourite number is eleven. It's two of a kind, just like you and your neighbour!",
    "Why was the calendar so good at Bingo? It knew all the dates in a row.",
    "What did one marker say to the other? Let's stick together.",
    "I would tell you a joke about the number sixty-nine, but it's upside down.",
)
