"""Shared pieces of the Python package's tests (run by scripts/test.sh after building it)."""

import warnings

import gadrl
import pytest


def pytest_configure(config):
    # Gymnasium's checker warns about unbounded observation boxes, which goal envs have.
    warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum).*")


@pytest.fixture(scope="session")
def all_tasks():
    return gadrl.tasks()


FETCH = [
    "rapier.fetch_reach",
    "rapier.fetch_push",
    "rapier.fetch_slide",
    "rapier.fetch_pick_and_place",
]
