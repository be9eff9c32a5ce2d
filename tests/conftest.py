"""Shared test configuration: hypothesis profile, slow marker, plotting backend, and one
background worker for the checks that run in their own processes."""

import os
from concurrent.futures import ThreadPoolExecutor

import matplotlib
import numpy as np
import pytest
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")

# numba compiles on first call, so a per-example deadline would be meaningless
settings.register_profile(
    "granpde",
    deadline=None,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
    print_blob=True,
)
settings.register_profile("granpde-ci", parent=settings.get_profile("granpde"), derandomize=True)
settings.load_profile(os.environ.get("GRANPDE_HYPOTHESIS_PROFILE", "granpde"))


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="run slow tests")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip_slow = pytest.mark.skip(reason="slow: run with --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip_slow)


#: one worker: the gallery scripts and notebooks (separate processes, each compiling its own
#: kernels) run on one core while pytest runs the in-process tests on the other
BACKGROUND = ThreadPoolExecutor(max_workers=1)


def pytest_collection_finish(session):
    """Start the subprocess checks of every collected module that has them
    (``start_background(executor, config)``: submit the jobs, keep the futures)."""
    started = set()
    for item in session.items:
        module = getattr(item, "module", None)
        start = getattr(module, "start_background", None)
        if start is not None and module not in started:
            started.add(module)
            start(BACKGROUND, session.config)


def pytest_unconfigure(config):
    BACKGROUND.shutdown(wait=True, cancel_futures=True)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
