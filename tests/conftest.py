"""Fixtures shared by the test modules, and the skipping of tests whose activity is missing.

The core's tests run on the sing-along of the plugin guide (``examples/singalong.py``), a
third party's activity, so they pass with every activity plugin blocked::

    FACILITATOR_BLOCK_PLUGINS=bingo,trivia python -m pytest -q tests/test_learning.py

A test that needs an activity plugin says so by asking for its fixture (``bingo``,
``trivia``) or with ``@pytest.mark.activity("bingo")``; where that plugin is blocked or not
installed the test is skipped, saying which, instead of failing on a missing activity.
"""

import importlib.util
import os
import random
import sys
from pathlib import Path
from types import ModuleType

import pytest

from facilitator.activity import Activity
from facilitator.plugins import BLOCK_ENV, ENTRY_POINT_GROUP, PluginHost, default_host

SINGALONG = Path(__file__).resolve().parents[1] / "examples" / "singalong.py"

# The fixtures that hand a test an activity plugin's activity, each named as its plugin.
ACTIVITY_FIXTURES = ("bingo", "trivia")


# --- activities that may be missing ----------------------------------------------------------


def _blocked() -> set[str]:
    """The entry-point names ``FACILITATOR_BLOCK_PLUGINS`` blocks, read as the host reads it."""
    return {name.strip() for name in os.environ.get(BLOCK_ENV, "").split(",") if name.strip()}


def _needed(item: pytest.Item) -> list[str]:
    """The activity plugins a test needs: through its fixtures and its ``activity`` marks."""
    fixtures = getattr(item, "fixturenames", ())  # a doctest item has none
    names = [name for name in ACTIVITY_FIXTURES if name in fixtures]
    for mark in item.iter_markers("activity"):
        if not mark.args:
            raise pytest.UsageError(f"{item.nodeid}: @pytest.mark.activity needs a plugin name")
        names.extend(mark.args)
    return list(dict.fromkeys(names))


def _why_missing(name: str) -> str | None:
    """Why the activity plugin ``name`` cannot be used here, or None when it can."""
    if name in _blocked():
        return f"{name} is blocked ({BLOCK_ENV})"
    # Asked only for a test that needs a plugin, so the core's tests load none.
    if name not in default_host().activities():
        return f"{name} is not installed (pip install ./plugins/{name})"
    return None


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    """Skip a test whose activity plugin is blocked or missing, before its fixtures run."""
    for name in _needed(item):
        why = _why_missing(name)
        if why is not None:
            pytest.skip(why)


@pytest.fixture(scope="session")
def bingo() -> Activity:
    """The Bingo activity installed through its entry point."""
    return default_host().activity("bingo")


@pytest.fixture(scope="session")
def trivia() -> Activity:
    """The Trivia activity installed through its entry point."""
    return default_host().activity("trivia")


# --- the sing-along: a third party's activity, always there -----------------------------------


@pytest.fixture(scope="session")
def singalong_module() -> ModuleType:
    """The sing-along example module, imported from its file (``examples/`` is no package)."""
    spec = importlib.util.spec_from_file_location("singalong", SINGALONG)
    assert spec is not None and spec.loader is not None, SINGALONG
    module = importlib.util.module_from_spec(spec)
    # In sys.modules while it runs, as an import would put it, so pydantic finds its names.
    sys.modules["singalong"] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def singalong(singalong_module: ModuleType) -> Activity:
    """The sing-along, registered on a host of its own as its entry point would register it."""
    host = PluginHost(load_entry_points=False)
    host.register(singalong_module, name="singalong")
    assert host.failures == ()
    return host.activity("singalong")


@pytest.fixture
def singalong_installed(
    singalong_module: ModuleType, monkeypatch: pytest.MonkeyPatch
) -> PluginHost:
    """Make the process-wide host the installed plugins plus the sing-along.

    For code that finds an activity by the name a file gives (a trajectory's header, a
    policy), as it finds an installed one.
    """
    import facilitator.plugins

    host = PluginHost()
    host.register(singalong_module, name="singalong")
    monkeypatch.setattr(facilitator.plugins, "_default_host", host)
    return host


@pytest.fixture(scope="session")
def singalong_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder holding the sing-along as pip installs a distribution: the module, and a
    ``.dist-info`` folder naming it under the ``facilitator`` entry-point group."""
    site = tmp_path_factory.mktemp("singalong-site")
    (site / "singalong.py").write_text(SINGALONG.read_text())
    info = site / "facilitator_singalong-0.1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: facilitator-singalong\nVersion: 0.1.0\n"
    )
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\nsingalong = singalong\n")
    return site


@pytest.fixture(scope="session")
def singalong_env(singalong_site: Path) -> dict[str, str]:
    """The environment for a child process (a ``facilitator`` command) that finds the
    sing-along installed beside whatever this one has; plugins blocked here stay blocked."""
    paths = [str(singalong_site), *filter(None, [os.environ.get("PYTHONPATH")])]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}


# --- ROS 2 -----------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def ros_domain() -> int:
    """A random ROS 2 domain for this test run, with discovery limited to this computer.

    Chosen afresh even where ``ROS_DOMAIN_ID`` is set, so a run never meets a robot (or
    another run) on the developer's own domain.
    """
    from facilitator_hardware.ros2.link import isolate

    return isolate(random.randint(1, 100))
