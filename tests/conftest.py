import os

import matplotlib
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
