"""Shared fixtures of the planner tests: an approximate nine-shape footprint catalogue."""

import pytest

from planner.footprint import Footprint, FootprintCatalogue

# Approximate values (the robot package computes the real ones from the robot description).
EXAMPLE_FOOTPRINTS = [
    Footprint("T", "00", 0.67, 1.08),
    Footprint("d", "01", 2.56, 0.32),
    Footprint("pL", "10", 1.59, 0.70, (0.0, 0.19)),
    Footprint("pR", "11", 1.59, 0.70, (0.0, -0.19)),
    Footprint("row", "100", 0.55, 1.30),
    Footprint("tri", "101", 1.10, 0.95),
    Footprint("L", "110", 1.60, 0.90, (0.3, 0.1)),
    Footprint("J", "111", 1.60, 0.90, (0.3, -0.1)),
    Footprint("s", "1000", 1.90, 0.62),
]


def example_catalogue() -> FootprintCatalogue:
    return FootprintCatalogue(EXAMPLE_FOOTPRINTS, travelling="T")


@pytest.fixture
def catalogue() -> FootprintCatalogue:
    return example_catalogue()
