"""Fixtures of the ccg_coopnav tests."""

import numpy as np
import pytest


@pytest.fixture
def rng():
    """A seeded generator: every test draws the same data on every run."""
    return np.random.default_rng(20251218)
