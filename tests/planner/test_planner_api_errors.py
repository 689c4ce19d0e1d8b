"""Bad input at the planner's public API: one clear ValueError line naming the value."""

import math

import numpy as np
import pytest

from planner import PLANNER_NAMES, make_planner, planner_options
from planner.footprint import Footprint, FootprintCatalogue, as_catalogue
from planner.observation import Observation
from planner.params import PlannerParams
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import EXAMPLE_FOOTPRINTS, box, example_catalogue, fig9_narrow_gap


def one_line(err) -> None:
    assert "\n" not in str(err.value)


# --- PlannerParams ---------------------------------------------------------------------
@pytest.mark.parametrize("values, message", [
    ({"c1": "0.5"}, r"c1 \(step_gain\) must be a real number, got '0.5' \(str\)"),
    ({"K": None}, r"K \(distance_factor_m\) must be a real number, got None"),
    ({"max_step_m": True}, r"max_step_m must be a real number, got True \(bool\)"),
    ({"d_s": [0.1]}, r"d_s \(safe_distance_m\) must be a real number"),
    ({"c1": math.nan}, r"c1 \(step_gain\) must be a finite number > 0, got nan"),
    ({"l": math.inf}, r"l \(memory_radius_m\) must be a finite number > 0, got inf"),
    ({"perturbation_m": math.nan}, "perturbation_m must be a finite number >= 0"),
    ({"phi": math.nan}, r"phi \(deadlock_angle_deg\) must be in \(0, 180\]"),
    ({"c3": 2.5}, r"c3 \(candidate_count\) must be an integer, got 2.5 \(float\)"),
    ({"c3": "16"}, r"c3 \(candidate_count\) must be an integer, got '16'"),
    ({"c3": True}, r"c3 \(candidate_count\) must be an integer, got True \(bool\)"),
    ({"c3": math.inf}, r"c3 \(candidate_count\) must be an integer, got inf"),
    ({"c3": math.nan}, r"c3 \(candidate_count\) must be an integer, got nan"),
    ({"deadlock_window": 2.5}, "deadlock_window must be an integer, got 2.5"),
    ({"deadlock_reversals": 1.5}, "deadlock_reversals must be an integer, got 1.5"),
    ({"perturbation_retries": 0.5}, "perturbation_retries must be an integer, got 0.5"),
    ({"memory_patience": "5"}, "memory_patience must be an integer, got '5'"),
    ({"failed_block_decisions": 2.2}, "failed_block_decisions must be an integer, got 2.2"),
    ({"travelling_configuration": 3}, "travelling_configuration must be a non-empty name"),
])
def test_params_wrong_type_or_non_finite(values, message):
    with pytest.raises(ValueError, match=message) as err:
        PlannerParams.from_mapping(values)
    one_line(err)


@pytest.mark.parametrize("mapping", [[("c1", 0.5)], "c1=0.5", 0.5, ("c1",)])
def test_params_from_non_mapping(mapping):
    with pytest.raises(ValueError, match="planner parameters must be a mapping name -> value.*"
                                         f"got {type(mapping).__name__}") as err:
        PlannerParams.from_mapping(mapping)
    one_line(err)


@pytest.mark.parametrize("key, value", [
    ("c3", 2.0), ("candidate_count", np.float64(24.0)), ("deadlock_window", 4.0),
    ("perturbation_retries", 0.0), ("memory_patience", np.int64(3)),
])
def test_params_integral_count_becomes_int(key, value):
    p = PlannerParams.from_mapping({key: value})
    stored = getattr(p, PlannerParams.ALIASES.get(key, key))
    assert stored == value and isinstance(stored, int | np.integer)
    assert not isinstance(stored, float)


def test_params_real_numbers_kept_as_given():
    p = PlannerParams.from_mapping({"c1": 1, "K": np.float64(2.0), "phi": 90})
    assert (p.step_gain, p.distance_factor_m, p.deadlock_angle_deg) == (1, 2.0, 90)
    assert PlannerParams().replace(c3=8.0).candidate_count == 8


# --- the travelling configuration --------------------------------------------------------
@pytest.mark.parametrize("kind", ["FootprintCatalogue", "dict", "list"])
@pytest.mark.parametrize("name", ["shape-shifting", "shape-shifting-no-memory", "bug2", "apf"])
def test_travelling_override_honoured_for_every_catalogue_kind(kind, name):
    cat = {"FootprintCatalogue": example_catalogue(),
           "dict": {fp.name: fp for fp in EXAMPLE_FOOTPRINTS},
           "list": list(EXAMPLE_FOOTPRINTS)}[kind]
    pl = make_planner(name, cat, {"travelling_configuration": "d"})
    assert pl.catalogue.travelling == "d"
    assert pl.home == "d"


def test_travelling_override_copies_the_catalogue():
    cat = example_catalogue()
    fixed = make_planner("fixed", cat, {"travelling_configuration": "d"})
    assert fixed.catalogue.travelling == "d" and fixed.allowed == ["d"]
    assert cat.travelling == "T"  # the caller's catalogue is untouched
    copy = as_catalogue(cat, "d")
    assert list(copy) == list(cat) and copy.narrow == cat.narrow
    assert copy.sweeps == cat.sweeps
    assert as_catalogue(cat, "T") is cat and as_catalogue(cat) is cat


@pytest.mark.parametrize("kind", ["FootprintCatalogue", "dict"])
def test_unknown_travelling_refused_for_every_catalogue_kind(kind):
    cat = example_catalogue() if kind == "FootprintCatalogue" else dict(example_catalogue())
    with pytest.raises(ValueError, match="travelling configuration 'Q' is not in the catalogue; "
                                         "expected one of: T, d, pL") as err:
        make_planner("shape-shifting", cat, {"travelling_configuration": "Q"})
    one_line(err)


@pytest.mark.parametrize("travelling", ["T", "b", 3])
def test_catalogue_refuses_explicit_travelling_not_in_it(travelling):
    with pytest.raises(ValueError, match=f"travelling configuration {travelling!r} is not in "
                                         f"the catalogue; expected one of: a$") as err:
        FootprintCatalogue([Footprint("a", "0", 1, 1)], travelling=travelling)
    one_line(err)


def test_catalogue_without_t_needs_a_travelling_name():
    fps = [Footprint("a", "0", 1, 1), Footprint("b", "1", 1, 0.5)]
    with pytest.raises(ValueError, match="travelling configuration 'T' is not in the catalogue; "
                                         "expected one of: a, b"):
        FootprintCatalogue(fps)
    assert FootprintCatalogue(fps, travelling="b").travelling == "b"
    # default parameters keep the catalogue's own travelling shape; asking for "T" fails
    assert make_planner("shape-shifting", FootprintCatalogue(fps, travelling="b")) \
        .catalogue.travelling == "b"
    with pytest.raises(ValueError, match="travelling configuration 'T'"):
        make_planner("shape-shifting", FootprintCatalogue(fps, travelling="b"),
                     {"travelling_configuration": "T"})
    pl = make_planner("shape-shifting", FootprintCatalogue(fps, travelling="b"),
                      {"travelling_configuration": "b"})
    assert pl.catalogue.travelling == "b"


@pytest.mark.parametrize("cat", [
    FootprintCatalogue([Footprint("a", "0", 1, 1)]),
    {"a": Footprint("a", "0", 1, 1)},
    [Footprint("a", "0", 1, 1)],
])
def test_one_shape_catalogue_travels_in_its_shape_by_default(cat):
    pl = make_planner("shape-shifting", cat)
    assert pl.catalogue.travelling == "a"
    with pytest.raises(ValueError, match="travelling configuration 'Q'.*expected one of: a"):
        make_planner("shape-shifting", cat, {"travelling_configuration": "Q"})


@pytest.mark.parametrize("cat", ["T", 5, None])
def test_catalogue_of_the_wrong_type(cat):
    with pytest.raises(ValueError, match="catalogue must be a FootprintCatalogue, a dict"):
        make_planner("shape-shifting", cat)


# --- make_planner, reset, decide ---------------------------------------------------------
def build(name, **kw):
    if name == "oracle":
        kw.setdefault("world", fig9_narrow_gap().world())
    return make_planner(name, example_catalogue(), **kw)


def observe(goal=(9.0, 0.0), pose=(0.0, 0.0, 0.0)):
    return fig9_narrow_gap().world().observe(pose, "T", goal)


@pytest.mark.parametrize("seed", [-1, 1.5, "0", True, None])
def test_seed_must_be_a_non_negative_integer(seed):
    with pytest.raises(ValueError, match=f"seed must be an integer >= 0, got {seed!r}$") as err:
        make_planner("shape-shifting", example_catalogue(), seed=seed)
    one_line(err)


def test_numpy_integer_seed_same_as_int():
    a, b = build("shape-shifting", seed=np.int64(3)), build("shape-shifting", seed=3)
    for pl in (a, b):
        pl.reset((0.0, 0.0, 0.0), (9.0, 0.0), "T")
    assert a.decide(observe()).target_xy == b.decide(observe()).target_xy


@pytest.mark.parametrize("name, takes", [
    ("shape-shifting", "allowed_configurations"),
    ("shape-shifting-no-memory", "allowed_configurations"),
    ("fixed", "configuration"),
    ("bug2", "configuration, step_m, heading_resolution_deg"),
    ("apf", "configuration, step_m, heading_resolution_deg, influence_m, repulsion, "
            "progress_window"),
    ("oracle", "grid, origin_xy, resolution_m, world, step_m, reconfiguration_cost_m, "
               "headings, turn_cost_m_per_rad"),
])
def test_unknown_option_names_the_options_taken(name, takes):
    assert ", ".join(planner_options(name)) == takes
    with pytest.raises(ValueError, match=f"planner '{name}' has no option 'bogus'; its "
                                         f"options: {takes}$") as err:
        make_planner(name, example_catalogue(), bogus=1)
    one_line(err)


def test_use_memory_is_set_by_the_name():
    with pytest.raises(ValueError, match="has no option 'use_memory'"):
        make_planner("shape-shifting", example_catalogue(), use_memory=False)


@pytest.mark.parametrize("name", [["fixed"], 3])
def test_planner_name_of_the_wrong_type(name):
    with pytest.raises(ValueError, match="unknown planner .*; valid names: shape-shifting"):
        make_planner(name, example_catalogue())


def test_allowed_configurations_string_refused():
    with pytest.raises(ValueError, match=r"allowed_configurations must be a list of names, got "
                                         r"'Tm' \(use \['Tm'\]\)"):
        make_planner("shape-shifting", example_catalogue(), allowed_configurations="Tm")


@pytest.mark.parametrize("name", PLANNER_NAMES)
def test_decide_before_reset_refused(name):
    pl = build(name)
    with pytest.raises(ValueError, match=r"call reset\(start_pose, goal_xy\) before "
                                         r"decide\(\)") as err:
        pl.decide(Observation((0, 0, 0), "T", np.zeros((0, 2)), (0, 0)))
    one_line(err)


@pytest.mark.parametrize("name", PLANNER_NAMES)
def test_observation_goal_must_be_the_reset_goal(name):
    pl = build(name)
    pl.reset((0.0, 0.0, 0.0), (9.0, 0.0), "T")
    with pytest.raises(ValueError, match=r"observation goal \(9.0, 1.0\) differs from the goal "
                                         r"\(9.0, 0.0\) given to reset\(\); call "
                                         r"reset\(start_pose, goal_xy\) to change the "
                                         r"goal") as err:
        pl.decide(observe(goal=(9.0, 1.0)))
    one_line(err)
    pl.decide(observe(goal=(9.0, 1e-12)))  # within the 1e-9 m tolerance
    pl.reset((0.0, 0.0, 0.0), (9.0, 1.0), "T")  # reset changes the goal
    assert pl.decide(observe(goal=(9.0, 1.0))).target_goal == (9.0, 1.0)


@pytest.mark.parametrize("name", PLANNER_NAMES)
def test_decide_needs_an_observation(name):
    pl = build(name)
    pl.reset((0.0, 0.0, 0.0), (9.0, 0.0), "T")
    with pytest.raises(ValueError, match="decide\\(\\) expects a planner.observation.Observation, "
                                         "got dict"):
        pl.decide({"pose": (0, 0, 0)})


@pytest.mark.parametrize("start, goal, message", [
    ((0.0, 0.0), (9.0, 0.0),
     r"start_pose must be 3 finite numbers \(x, y, yaw\), got \(0.0, 0.0\)"),
    ((0.0, 0.0, 0.0, 0.0), (9.0, 0.0), "start_pose must be 3 finite numbers"),
    ((0.0, math.nan, 0.0), (9.0, 0.0), "start_pose must be 3 finite numbers"),
    ((0.0, 0.0, math.inf), (9.0, 0.0), "start_pose must be 3 finite numbers"),
    ("abc", (9.0, 0.0), "start_pose must be 3 finite numbers"),
    ((0.0, "1", 0.0), (9.0, 0.0), "start_pose must be 3 finite numbers"),
    (None, (9.0, 0.0), "start_pose must be 3 finite numbers"),
    ((0.0, 0.0, 0.0), (math.nan, 0.0),
     r"goal_xy must be 2 finite numbers \(x, y\), got \(nan, 0.0\)"),
    ((0.0, 0.0, 0.0), (9.0,), "goal_xy must be 2 finite numbers"),
    ((0.0, 0.0, 0.0), (9.0, 0.0, 0.0), "goal_xy must be 2 finite numbers"),
    ((0.0, 0.0, 0.0), (True, False), "goal_xy must be 2 finite numbers"),
    ((0.0, 0.0, 0.0), 9.0, "goal_xy must be 2 finite numbers"),
])
@pytest.mark.parametrize("name", PLANNER_NAMES)
def test_reset_checks_start_pose_and_goal(name, start, goal, message):
    pl = build(name)
    with pytest.raises(ValueError, match=message) as err:
        pl.reset(start, goal, "T")
    one_line(err)


@pytest.mark.parametrize("configuration", ["Q", ["T"]])
def test_reset_unknown_configuration(configuration):
    with pytest.raises(ValueError, match="unknown configuration .*; catalogue has T, d"):
        build("shape-shifting").reset((0, 0, 0), (9, 0), configuration)


def test_reset_takes_arrays_and_integers():
    pl = build("shape-shifting")
    pl.reset(np.array([0, 0, 0]), np.array([9.0, 0.0]), "T")
    assert pl.start_pose == (0.0, 0.0, 0.0) and pl.goal.tolist() == [9.0, 0.0]
    pl.decide(observe())


# --- run_episode -------------------------------------------------------------------------
def box_world():
    return PlanarWorld([box(3.0, -1.0, 4.0, 1.0)], (-2.0, -3.0, 8.0, 3.0))


@pytest.mark.parametrize("goal", [(3.5, 0.0), (3.01, 0.99)])
def test_run_episode_goal_inside_an_obstacle(goal):
    with pytest.raises(ValueError, match=rf"goal \({goal[0]}, {goal[1]}\) lies inside an "
                                         r"obstacle; expected a goal in free space") as err:
        run_episode(box_world(), build("fixed"), (0.0, 0.0, 0.0), goal)
    one_line(err)


def test_run_episode_goal_inside_an_occupied_grid_cell():
    grid = np.zeros((20, 20), dtype=bool)
    grid[8:12, 14:16] = True
    world = PlanarWorld.from_grid(grid, (0.0, 0.0), 0.5)
    with pytest.raises(ValueError, match="lies inside an obstacle"):
        run_episode(world, build("fixed"), (2.0, 5.0, 0.0), (7.25, 5.0))


@pytest.mark.parametrize("kw, message", [
    ({"max_decisions": 0}, "max_decisions must be an integer >= 1, got 0$"),
    ({"max_decisions": -5}, "max_decisions must be an integer >= 1, got -5$"),
    ({"max_decisions": 10.5}, "max_decisions must be an integer >= 1, got 10.5$"),
    ({"max_decisions": True}, "max_decisions must be an integer >= 1, got True$"),
    ({"stuck_decisions": 0}, "stuck_decisions must be an integer >= 1, got 0$"),
    ({"goal_tolerance_m": 0.0}, "goal_tolerance_m must be None or a finite number > 0"),
    ({"goal_tolerance_m": math.nan}, "goal_tolerance_m must be None or a finite number > 0"),
    ({"goal_tolerance_m": "0.2"}, "goal_tolerance_m must be None or a finite number > 0"),
    ({"configuration": ["T"]}, r"unknown configuration \['T'\]; catalogue has T, d"),
])
def test_run_episode_bad_arguments(kw, message):
    with pytest.raises(ValueError, match=message) as err:
        run_episode(box_world(), build("fixed"), (0.0, 0.0, 0.0), (6.0, 0.0), **kw)
    one_line(err)


@pytest.mark.parametrize("start, goal, message", [
    ((0.0, 0.0), (6.0, 0.0), "start_pose must be 3 finite numbers"),
    ((0.0, 0.0, math.nan), (6.0, 0.0), "start_pose must be 3 finite numbers"),
    ((0.0, 0.0, 0.0), (math.nan, 0.0), "goal must be 2 finite numbers"),
    ((0.0, 0.0, 0.0), (6.0, 0.0, 1.0), "goal must be 2 finite numbers"),
])
def test_run_episode_bad_start_or_goal(start, goal, message):
    with pytest.raises(ValueError, match=message):
        run_episode(box_world(), build("fixed"), start, goal)


def test_run_episode_one_decision_and_a_goal_beside_an_obstacle():
    rec = run_episode(box_world(), build("fixed"), (0.0, 0.0, 0.0), (6.0, 0.0), max_decisions=1)
    assert rec.status == "timeout" and rec.decisions == 1
    rec = run_episode(box_world(), build("shape-shifting"), (0.0, 0.0, 0.0), (1.5, 0.0),
                      max_decisions=40)
    assert rec.status == "reached"


def test_observation_drops_non_finite_points():
    pts = np.array([[1.0, 0.0], [np.nan, 0.0], [2.0, np.inf], [3.0, 1.0]])
    obs = Observation((0, 0, 0), "T", pts, (9, 0))
    assert obs.obstacle_points.tolist() == [[1.0, 0.0], [3.0, 1.0]]
    assert "dropped silently" in Observation.__doc__


@pytest.mark.parametrize("name, options, match", [
    ("bug2", {"heading_resolution_deg": 0}, "heading_resolution_deg must be a finite number > 0"),
    ("apf", {"heading_resolution_deg": -10}, "heading_resolution_deg"),
    ("apf", {"heading_resolution_deg": 400}, "<= 360"),
    ("apf", {"influence_m": 0}, "influence_m must be a finite number > 0"),
    ("apf", {"repulsion": float("nan")}, "repulsion"),
    ("bug2", {"step_m": "0.3"}, "step_m"),
])
def test_baseline_options_are_checked(name, options, match):
    with pytest.raises(ValueError, match=match):
        make_planner(name, example_catalogue(), **options)


def test_oracle_step_is_checked():
    with pytest.raises(ValueError, match="step_m must be a finite number > 0, got -1"):
        make_planner("oracle", example_catalogue(), world=fig9_narrow_gap().world(), step_m=-1)


def test_numpy_scalars_are_numbers_for_the_baselines():
    for name, options in (("bug2", {"step_m": np.float32(0.3),
                                    "heading_resolution_deg": np.int64(10)}),
                          ("apf", {"influence_m": np.float32(1.0), "repulsion": np.int64(0)})):
        make_planner(name, example_catalogue(), **options)
    with pytest.raises(ValueError, match="repulsion"):
        make_planner("apf", example_catalogue(), repulsion=True)


def test_a_catalogues_own_travelling_shape_is_kept_by_default():
    t, d = EXAMPLE_FOOTPRINTS[0], EXAMPLE_FOOTPRINTS[1]
    cat = FootprintCatalogue([t, d], travelling="d")
    for name in ("shape-shifting", "fixed", "bug2"):
        assert make_planner(name, cat).catalogue.travelling == "d"
    assert make_planner("shape-shifting", cat, {"travelling_configuration": "T"}) \
        .catalogue.travelling == "T"
