import numpy as np
import pytest


@pytest.fixture
def rng():
    """numpy generator for test data (the library's own randomness uses cmlarm.Rng)."""
    return np.random.default_rng(12345)
