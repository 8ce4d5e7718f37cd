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


@pytest.fixture(autouse=True)
def _fresh_kernel_choice(monkeypatch):
    """Each test starts as a new process would: the numpy kernel until the compiled one pays.

    (ftw.membership keeps the choice per process; without this, which kernel a test ran would
    depend on the tests before it.)
    """
    membership = importlib.import_module("ftw.membership")
    monkeypatch.setattr(membership, "_kernel_state", {"module": None, "points": 0})
