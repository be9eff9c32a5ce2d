"""Shared test configuration: hypothesis profile, slow marker, plotting backend, and one
background worker for the checks that run in their own processes."""

import os
import shutil
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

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
    """Start the subprocess checks of every collected module that has them:
    ``start_background(submit)`` calls ``submit(name, job, *args)``, which runs
    ``job(*args, folder)`` on the worker with a fresh folder and returns its future."""
    modules = {}
    for item in session.items:
        module = getattr(item, "module", None)
        if hasattr(module, "start_background"):
            modules[module.__name__] = module
    if not modules:
        return
    base = Path(tempfile.mkdtemp(prefix="granpde-tests-"))
    session.config.add_cleanup(lambda: shutil.rmtree(base, ignore_errors=True))
    for name, module in modules.items():
        module.start_background(_submitter(base / name.rsplit(".", 1)[-1]))


def _submitter(root: Path):
    def submit(name, job, *args):
        folder = root / name
        folder.mkdir(parents=True)
        return BACKGROUND.submit(job, *args, folder)

    return submit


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
