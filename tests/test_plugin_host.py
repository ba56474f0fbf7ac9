"""The plugin host, driven through real entry points of distributions put on ``sys.path``.

Each test installs throw-away distributions (a ``.dist-info`` folder with ``METADATA`` and
``entry_points.txt``, beside the plugin module) exactly as pip would lay them out, so the host
finds them with ``importlib.metadata`` like any third-party plugin.
"""

import subprocess
import sys
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from test_check_activity import CountingActivity

import facilitator
import facilitator.hookspecs
from facilitator.errors import FacilitatorError, UnknownActivityError
from facilitator.hookspecs import hookimpl
from facilitator.plugins import BLOCK_ENV, ENTRY_POINT_GROUP, PluginFailure, PluginHost
from facilitator.testing import check_activity

WORKING = """
from facilitator.hookspecs import hookimpl
from test_check_activity import CountingActivity

CALLS = []


@hookimpl
def facilitator_register_activities(register):
    CALLS.append("activities")
    register(CountingActivity())


@hookimpl
def facilitator_register_robot_backends(register):
    register("counting-robot", dict)
"""

IMPORT_RAISES = """
raise RuntimeError("no camera driver on this machine")
"""

REGISTER_RAISES = """
from facilitator.hookspecs import hookimpl


@hookimpl
def facilitator_register_activities(register):
    raise ValueError("the activity's data files are missing")


@hookimpl
def facilitator_register_robot_backends(register):
    raise OSError("no serial port")
"""

NOT_AN_ACTIVITY = """
from facilitator.hookspecs import hookimpl


@hookimpl
def facilitator_register_activities(register):
    register("chess")
"""

MISSPELLED = """
from facilitator import hookimpl
from test_check_activity import CountingActivity


@hookimpl
def facilitator_register_activites(register):
    register(CountingActivity())


@hookimpl
def facilitator_register_robot_backends(register):
    register("misspelled-robot", dict)
"""

WRONG_ARGUMENT = """
from facilitator import hookimpl


@hookimpl
def facilitator_register_commands(register):
    register("wrong-command")


@hookimpl
def facilitator_register_robot_backends(add):
    add("wrong-robot", dict)
"""

Install = Callable[[str, str], str]


@pytest.fixture
def install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Install]:
    """``install(entry_point_name, source)`` lays out a distribution whose plugin is ``source``.

    Returns the plugin's module name, unique to the test so no import is shared between tests.
    """
    site = tmp_path / "site"
    site.mkdir()
    monkeypatch.syspath_prepend(str(site))
    modules: list[str] = []

    def install_one(name: str, source: str) -> str:
        module = f"plugin_{name}_{uuid.uuid4().hex[:8]}"
        dist = f"facilitator_test_{module}"
        info = site / f"{dist}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
        (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{name} = {module}\n")
        (site / f"{module}.py").write_text(source)
        modules.append(module)
        return module

    yield install_one
    for module in modules:
        sys.modules.pop(module, None)


def failure_names(host: PluginHost) -> set[str]:
    return {failure.name for failure in host.failures}


def test_a_working_plugin_supplies_its_activity(install: Install) -> None:
    install("counting", WORKING)
    host = PluginHost()
    activity = host.activity("counting")
    assert isinstance(activity, CountingActivity)
    assert "counting" not in failure_names(host)
    check_activity(activity)


def test_a_plugin_whose_import_raises_is_reported_and_the_others_still_work(
    install: Install,
) -> None:
    install("counting", WORKING)
    install("broken", IMPORT_RAISES)
    host = PluginHost()
    assert "counting" in host.activities()
    assert PluginFailure("broken", "RuntimeError: no camera driver on this machine") in (
        host.failures
    )


def test_a_plugin_failing_to_register_is_reported_before_activities_are_asked_for(
    install: Install,
) -> None:
    install("counting", WORKING)
    install("faulty", REGISTER_RAISES)
    host = PluginHost()
    failures = host.failures
    assert PluginFailure("faulty", "ValueError: the activity's data files are missing") in failures
    assert PluginFailure("faulty", "OSError: no serial port") in failures
    assert "counting" in host.activities()
    assert "counting-robot" in host.robot_backends()


def test_asking_again_does_not_repeat_a_failure(install: Install) -> None:
    install("faulty", REGISTER_RAISES)
    host = PluginHost()
    first = host.failures
    host.register(CountingActivityPlugin(), name="late")
    host.activities()
    host.robot_backends()
    assert host.failures == first
    assert "counting" in host.activities()


def test_a_plugin_registering_something_else_is_reported(install: Install) -> None:
    install("chess", NOT_AN_ACTIVITY)
    host = PluginHost()
    (failure,) = [f for f in host.failures if f.name == "chess"]
    assert failure.error == "TypeError: 'chess' is not a facilitator Activity"


def test_blocked_plugins_are_not_even_imported(
    install: Install, monkeypatch: pytest.MonkeyPatch
) -> None:
    working = install("counting", WORKING)
    broken = install("broken", IMPORT_RAISES)
    monkeypatch.setenv(BLOCK_ENV, " counting, broken ")
    host = PluginHost()
    assert "counting" not in host.activities()
    assert not failure_names(host) & {"counting", "broken"}
    assert working not in sys.modules
    assert broken not in sys.modules


def test_blocking_is_by_entry_point_name(install: Install, monkeypatch: pytest.MonkeyPatch) -> None:
    install("counting", WORKING)
    install("broken", IMPORT_RAISES)
    monkeypatch.setenv(BLOCK_ENV, "broken")
    host = PluginHost()
    assert "counting" in host.activities()
    assert "broken" not in failure_names(host)


def test_entry_points_load_lazily_and_once(install: Install) -> None:
    module = install("counting", WORKING)
    host = PluginHost()
    assert module not in sys.modules
    host.activities()
    host.activities()
    host.activity("counting")
    assert sys.modules[module].CALLS == ["activities"]


def test_an_unknown_activity_names_the_installed_ones(install: Install) -> None:
    install("counting", WORKING)
    host = PluginHost()
    with pytest.raises(UnknownActivityError) as caught:
        host.activity("chess")
    message = str(caught.value)
    assert "'chess'" in message
    installed = message.split("installed: ")[1].split(")")[0].split(", ")
    assert "counting" in installed
    assert installed == sorted(host.activities())


def test_an_unknown_activity_whose_plugin_failed_says_why(install: Install) -> None:
    install("broken", IMPORT_RAISES)
    host = PluginHost()
    with pytest.raises(UnknownActivityError, match="RuntimeError: no camera driver"):
        host.activity("broken")


class CountingActivityPlugin:
    """A plugin object registered directly, as an embedding script would."""

    def __init__(self, activity: CountingActivity | None = None) -> None:
        self.activity = activity or CountingActivity()

    @hookimpl
    def facilitator_register_activities(self, register: Callable[[object], None]) -> None:
        register(self.activity)


def test_two_activities_with_one_name_are_an_error() -> None:
    host = PluginHost(load_entry_points=False)
    host.register(CountingActivityPlugin(), name="one")
    host.register(CountingActivityPlugin(), name="two")
    with pytest.raises(FacilitatorError, match="two plugins supply an activity named 'counting'"):
        host.activities()


def test_a_host_without_entry_points_sees_only_what_is_registered() -> None:
    host = PluginHost(load_entry_points=False)
    assert host.activities() == {}
    host.register(CountingActivityPlugin(), name="one")
    assert list(host.activities()) == ["counting"]
    assert host.failures == ()


@pytest.mark.parametrize(
    "module",
    ["facilitator.models", "facilitator.recording", "facilitator.jsonio", "facilitator.testing"],
)
def test_data_modules_import_no_heavy_library(module: str) -> None:
    heavy = ["textual", "cv2", "pocketsphinx", "sklearn"]
    code = (
        f"import sys, {module}\n"
        f"print(','.join(m for m in {heavy!r} if m in sys.modules) or 'none')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert done.stdout.strip() == "none"


TAKES_LOCAL = """
from facilitator.hookspecs import hookimpl


def rover(settings):
    '''A rover that claims a name another plugin has.'''


@hookimpl
def facilitator_register_robot_backends(register):
    register("rover", rover)
    register("simulator", rover)
"""


def test_a_robot_backend_name_taken_twice_is_reported(install: Install) -> None:
    install("rovers", TAKES_LOCAL)
    host = PluginHost()
    backends = host.robot_backends()
    assert backends["simulator"].plugin == "builtin"
    assert backends["rover"].plugin == "rovers"
    assert backends["rover"].summary == "A rover that claims a name another plugin has."
    (failure,) = [f for f in host.failures if f.name == "rovers"]
    assert "robot backend 'simulator' is already supplied by plugin 'builtin'" in failure.error
    with pytest.raises(FacilitatorError, match="unknown robot 'tank'"):
        host.robot_backend("tank")


def test_hookimpl_is_importable_from_the_package_as_the_same_marker() -> None:
    from facilitator import hookimpl as from_package

    assert from_package is facilitator.hookspecs.hookimpl
    assert from_package.project_name == ENTRY_POINT_GROUP


def test_importing_the_package_loads_no_activity_contract() -> None:
    code = (
        "import sys\n"
        "from facilitator import hookimpl\n"
        "print(','.join(m for m in ('facilitator.hookspecs', 'pydantic') if m in sys.modules)"
        " or 'none')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert done.stdout.strip() == "none"


def test_a_misspelled_hook_is_reported_with_its_name_and_the_others_still_work(
    install: Install,
) -> None:
    install("counting", WORKING)
    install("typo", MISSPELLED)
    host = PluginHost()
    (failure,) = [f for f in host.failures if f.name == "typo"]
    assert "unknown hook 'facilitator_register_activites'" in failure.error
    assert "did you mean 'facilitator_register_activities'?" in failure.error
    # The plugin is refused whole: its correctly named hook is not used either.
    assert "misspelled-robot" not in host.robot_backends()
    assert "counting-robot" in host.robot_backends()
    assert "counting" in host.activities()  # one plugin supplies it, not two


def test_a_misspelled_hook_in_a_registered_plugin_is_reported() -> None:
    class Misspelled:
        @hookimpl
        def facilitator_register_activites(self, register: Callable[[object], None]) -> None:
            register(CountingActivity())

    host = PluginHost(load_entry_points=False)
    host.register(Misspelled(), name="typo")
    host.register(CountingActivityPlugin(), name="fine")
    (failure,) = host.failures
    assert failure.name == "typo"
    assert "unknown hook 'facilitator_register_activites'" in failure.error
    assert list(host.activities()) == ["counting"]


def test_an_optional_hook_of_another_host_is_not_an_error() -> None:
    class Optional:
        @hookimpl(optionalhook=True)
        def facilitator_register_songs(self, register: Callable[[object], None]) -> None:
            """A hook some newer core may call."""

    host = PluginHost(load_entry_points=False)
    host.register(Optional(), name="optional")
    assert host.failures == ()


def test_a_hook_with_an_argument_the_spec_lacks_refuses_the_whole_plugin(
    install: Install,
) -> None:
    install("wrong", WRONG_ARGUMENT)
    host = PluginHost()
    (failure,) = [f for f in host.failures if f.name == "wrong"]
    assert "facilitator_register_robot_backends" in failure.error
    assert "add" in failure.error
    assert "wrong-robot" not in host.robot_backends()
    assert "wrong-command" not in host.commands()
