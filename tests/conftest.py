import matplotlib
import pytest
from hypothesis import settings

matplotlib.use("Agg")

settings.register_profile("vibstab", derandomize=True, deadline=None, max_examples=60)
settings.load_profile("vibstab")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")
