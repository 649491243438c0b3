"""Shared test set-up: loud floating-point errors, deterministic law registry."""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# Only granucoh's own laws unless a test builds its own registry: stray
# installed plugins must not change results.
os.environ.setdefault("GRANUCOH_DISABLE_PLUGINS", "1")

settings.register_profile(
    "granucoh", deadline=None, max_examples=150, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("granucoh")


@pytest.fixture(autouse=True)
def _raise_on_float_errors():
    old = np.seterr(all="raise", under="ignore")  # gradual underflow is harmless
    yield
    np.seterr(**old)


@pytest.fixture
def pair():
    import granucoh

    return granucoh.paper_pair()


def pytest_addoption(parser):
    parser.addoption("--run-slow", action="store_true", help="also run tests marked slow")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--run-slow"):
        return
    skip = pytest.mark.skip(reason="slow study: run with --run-slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(autouse=True)
def _compiled_path_not_asked_for_after_a_test():
    """``compiled.warm()`` lasts for the process; a test that calls it must not make the
    tests after it compile every scene they meet."""
    yield
    import sys

    module = sys.modules.get("granucoh.integrators.compiled")
    if module is not None:
        module._EAGER.clear()
