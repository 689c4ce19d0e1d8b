"""Helpers shared by the tests that run planners on generated buildings."""

import pytest


def _run_generated(seed: int, planner: str = "shape-shifting"):
    """``planner`` on generated building ``seed`` in the planar engine with the study's
    budgets (1500 decisions, 1800 s); returns (result dict, the closed Simulation, whose
    planner and episode keep their records)."""
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(seed)
    with Simulation(scene, planner=planner, engine="planar", max_decisions=1500,
                    max_time_s=1800) as sim:
        result = sim.run()
    return result, sim


@pytest.fixture
def run_generated():
    """:func:`_run_generated`, for the tests that take it."""
    return _run_generated
