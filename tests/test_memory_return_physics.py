"""The memory's return in physics (planner/README.md, "Memory"): a shortcut of the return
is a motion the robot never made, so the scan alone vouches for it; when the executor stops
one, the return drives back along the exact reverse of the way out, which the robot has
driven already."""

import pytest


@pytest.mark.slow
def test_a_blocked_return_shortcut_falls_back_to_the_way_out_in_physics():
    # generated building 1002 in PyBullet: the "d" returning to P_mi by shortcuts turns in
    # place against a 5 cm lumber that no beam of the scan reaches; each turn is blocked
    # and undone. Before the fallback it turned there ten times, then shuttled, and the
    # run ended "stuck" after 114 decisions
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(1002)
    with Simulation(scene, planner="shape-shifting", engine="bullet", max_decisions=1500,
                    max_time_s=1800) as sim:
        planner, fallbacks = sim.planner, []
        missed = planner._shortcut_missed

        def watch(s):
            exact = planner._return_exact
            missed(s)
            if planner._return_exact and not exact:
                fallbacks.append(planner.decision_count)

        planner._shortcut_missed = watch
        result = sim.run()
    assert fallbacks, "no shortcut of a return was blocked"
    assert result["status"] == "reached", (result["status"], result["decisions"])
    assert result["memory_returns"] >= 1
