"""The ``local`` backend on replayed cameras: the robot stack as it runs on this computer.

The camera and IR camera are folders of frames, replayed as a camera would give them; the
frames were rendered by the Bingo room renderer and written as PNG files. Nothing is moved
(``--no-drive``). When the frames run out, the cameras go silent and the robot pauses.
"""

from pathlib import Path

import cv2
import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import Command
from facilitator.perception import perception_of
from facilitator.plugins import default_host
from facilitator.robot import RobotSettings
from facilitator.supervision import SessionStopped, Supervisor
from facilitator_hardware.local import local_robot

BINGO = default_host().activity("bingo")


def frames(folder: Path, *, requests: set[int], steps: int) -> Path:
    """Frames for ``steps`` steps of a room of four where ``requests`` seats ask for help.

    Each step the robot takes two IR frames and, beside a player asking for help, up to four
    camera frames.
    """
    simulator = BINGO.simulator()
    simulator.reset(seed=0, players=4)
    world = simulator.world
    users = tuple(
        u.model_copy(
            update={"assistance_request": u.seat in requests, "request_since": 0}
            if u.seat in requests
            else {}
        )
        for u in world.users
    )
    world = world.model_copy(update={"users": users})
    renderer = perception_of(BINGO).room_renderer(players=4)
    rng = np.random.default_rng(1)
    (folder / "camera").mkdir(parents=True)
    (folder / "ir").mkdir()
    for index in range(steps * 2):
        cv2.imwrite(str(folder / "ir" / f"{index:03d}.png"), renderer.ir(world, rng))
    for index in range(steps * 4):
        cv2.imwrite(str(folder / "camera" / f"{index:03d}.png"), renderer.camera(world, rng))
    return folder


class Log(list):
    def __call__(self, line: str) -> None:
        self.append(line)


def test_the_local_robot_reads_replayed_cameras_then_pauses_when_they_fall_silent(tmp_path):
    folder = frames(tmp_path, requests={2}, steps=3)
    log = Log()
    supervisor = Supervisor(announce=log, attended=False)
    settings = RobotSettings(
        activity=BINGO, players=4, supervisor=supervisor, drive=False, mute=True,
        camera=str(folder / "camera"), ir_camera=str(folder / "ir"),
        options={"sensor_timeout": "0.2", "silence_limit": "0.5"},
    )  # fmt: skip
    robot = local_robot(settings)
    repertoire = BINGO.repertoire()
    first = robot.reset(seed=0, players=4)
    assert [u.id for u in first.requests] == ["p3"], "the IR frame shows seat 3 asking"
    greeted = robot.perform(Command(behavior="greeting"), repertoire.get("greeting"))
    assert greeted.observation.greeted and greeted.observation.requests[0].id == "p3"
    assert greeted.observation.requests[0].request_since == 0, "a waiting request keeps its start"
    went = robot.perform(
        Command(behavior="navigate_to_user", target="p3"), repertoire.get("navigate_to_user")
    )
    assert went.observation.robot.at_user == "p3"
    assert any("arrived" in e.text for e in went.events)
    with pytest.raises(SessionStopped):  # the IR folder holds no frame for a fourth step
        robot.perform(Command(behavior="encourage", target="p3"), repertoire.get("encourage"))
    assert any("sent no frame" in line for line in log)
    robot.close()


def test_a_camera_that_cannot_be_opened_is_one_clear_error(tmp_path):
    settings = RobotSettings(
        activity=BINGO, players=4, supervisor=Supervisor(announce=Log()), drive=False,
        mute=True, camera=str(tmp_path / "nowhere.avi"), ir_camera=str(tmp_path / "ir"),
    )  # fmt: skip
    with pytest.raises(FacilitatorError, match=r"nowhere\.avi"):
        local_robot(settings)
