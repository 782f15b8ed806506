"""Shared pieces of the Python package's tests (run by scripts/test.sh after building it)."""

import gadrl
import pytest


@pytest.fixture(scope="session")
def all_tasks():
    return gadrl.tasks()


FETCH = [
    "rapier.fetch_reach",
    "rapier.fetch_push",
    "rapier.fetch_slide",
    "rapier.fetch_pick_and_place",
]
