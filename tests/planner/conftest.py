"""Shared fixtures of the planner tests: the approximate nine-shape footprint catalogue."""

import pytest

from planner.footprint import FootprintCatalogue
from planner.scenarios import EXAMPLE_FOOTPRINTS, example_catalogue

__all__ = ["EXAMPLE_FOOTPRINTS", "example_catalogue"]


@pytest.fixture
def catalogue() -> FootprintCatalogue:
    return example_catalogue()
