"""A pytest plugin for activity authors: every installed activity as a fixture.

Installed with facilitator (entry point ``pytest11``), it gives tests the fixture
``installed_activity``: a test that asks for it runs once per activity installed through the
``facilitator`` entry points (those ``FACILITATOR_BLOCK_PLUGINS`` blocks left out), so a
plugin's suite can check the contract on whatever is installed beside it::

    from facilitator.testing import check_activity

    def test_the_activity_contract(installed_activity):
        check_activity(installed_activity)

The plugins load only when a test asks for the fixture.
"""

from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from facilitator.activity import Activity


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """Run a test that asks for ``installed_activity`` once per installed activity."""
    if "installed_activity" not in metafunc.fixturenames:
        return
    from facilitator.plugins import default_host

    names = sorted(default_host().activities())
    metafunc.parametrize("installed_activity", names, indirect=True)


@pytest.fixture
def installed_activity(request: pytest.FixtureRequest) -> "Activity":
    """One installed activity (the test runs once for each)."""
    from facilitator.plugins import default_host

    name = getattr(request, "param", None)
    if name is None:
        pytest.skip("no facilitator activity is installed")
    return default_host().activity(name)
