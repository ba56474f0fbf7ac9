"""Save an SVG screenshot of the Demonstrate screen, as shown in the README.

``python -m facilitator.tui.screenshot docs/images/demonstrate.svg [--size 120x40]`` plays
the first steps of a coverage game (seed 3) by keys, with guided teaching on, into a
throw-away data folder, then lets Textual save the screen.
"""

import argparse
import asyncio
import tempfile
from pathlib import Path

from facilitator.tui.app import TeachingApp
from facilitator.tui.scripted import give
from facilitator.tui.session import StartOptions


async def shoot(path: Path, size: tuple[int, int], steps: int) -> None:
    """Play ``steps`` commands, then save the screen to ``path``."""
    with tempfile.TemporaryDirectory() as data:
        app = TeachingApp(
            "bingo",
            data_root=Path(data),
            options=StartOptions(seed=3, coverage=True, demonstrator="Ann"),
        )
        async with app.run_test(size=size) as pilot:
            await pilot.press("enter")
            session = app.session
            assert session is not None  # Enter started the game
            for _ in range(steps):
                await app.workers.wait_for_complete()
                await pilot.pause()
                demo = session.demonstration
                assert demo is not None
                await give(pilot, session.activity.instructed(demo.observation))
            await app.workers.wait_for_complete()
            await pilot.pause()
            path.parent.mkdir(parents=True, exist_ok=True)
            app.save_screenshot(filename=path.name, path=str(path.parent))


def main() -> None:
    """Command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", type=Path)
    parser.add_argument("--size", default="120x40", help="terminal size, e.g. 120x40")
    parser.add_argument("--steps", type=int, default=27, help="commands to give first")
    args = parser.parse_args()
    width, height = (int(n) for n in args.size.lower().split("x"))
    asyncio.run(shoot(args.output, (width, height), args.steps))


if __name__ == "__main__":
    main()
