import importlib
import os

import matplotlib
import pytest
from hypothesis import settings

matplotlib.use("Agg")
# Derandomised so that CI reruns the same examples; FTW_RANDOM=1 explores new ones locally.
settings.register_profile(
    "ftw",
    deadline=None,
    max_examples=int(os.environ.get("FTW_EXAMPLES", "40")),
    derandomize=os.environ.get("FTW_RANDOM") != "1",
)
settings.load_profile("ftw")


# Module and session fixtures that cost seconds: the tests using one share a process under
# pytest-xdist (--dist loadgroup), so that each is computed once, not once per worker.
_SHARED_FIXTURES = ("reproduced", "symmetric_optimum", "cluster")


def pytest_collection_modifyitems(config, items):
    for item in items:
        shared = [name for name in _SHARED_FIXTURES if name in getattr(item, "fixturenames", ())]
        if shared:
            item.add_marker(pytest.mark.xdist_group(shared[0]))


@pytest.fixture(autouse=True)
def _fresh_kernel_choice(monkeypatch):
    """Each test starts as a new process would: the numpy kernel until the compiled one pays.

    (ftw.membership keeps the choice per process; without this, which kernel a test ran would
    depend on the tests before it.)
    """
    membership = importlib.import_module("ftw.membership")
    monkeypatch.setattr(membership, "_kernel_state", {"module": None, "points": 0})
