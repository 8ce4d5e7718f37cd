import os

import matplotlib
from hypothesis import settings

matplotlib.use("Agg")
settings.register_profile("ftw", deadline=None, max_examples=int(os.environ.get("FTW_EXAMPLES", "40")))
settings.load_profile("ftw")
