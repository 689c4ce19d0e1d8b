# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 9. Reproducing the paper's Figs. 9-11 over seeds: `batch` and the study
#
# The paper's experiments make three claims, each shown by one run:
#
# - **Fig. 9**: locked in "T" the robot deadlocks at A and escapes by boundary following to B
#   (where $d_{BG} < D_{block}$); the shape-shifting robot passes the narrow space in "d",
#   and its path $L = \sum_i |q_i - q_{i-1}|$ is clearly shorter;
# - **Fig. 10**: with both abilities it reaches a goal the fixed shape cannot reach at all;
#   Fig. 10(b) plots the distance to the goal $D_{rG}$ along the run;
# - **Fig. 11**: with the Reconfiguration Memory, a deadlock within $l$ of a
#   reconfiguration point sends the robot back there, and the unnecessary boundary following
#   shrinks.
#
# The method is randomised (eqs. (2) and (7) draw from `rand`), so one run proves little.
# This notebook teaches how to turn each claim into numbers over seeds, with their spread:
# first with `planner.planar_world.run_episode` on the planar readings of the three figures
# (`planner.scenarios`), then with `amoeba_bullet.batch.run_batch`, the engine behind
# `amoeba-bullet batch`, on a scene file, summarised as the navigation study
# (`amoeba_bullet.study`, `amoeba-bullet study`) summarises its runs: success where the
# oracle reaches the goal and the path against the oracle's, $L / L^*$. The runs are kept
# small (a few seeds, capped decisions) so the notebook executes in well under a minute;
# raise `SEEDS` for a real study.

# %%
import json
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, Markdown, display
from matplotlib.patches import Polygon

from amoeba_bullet import batch, study
from amoeba_bullet.simulation import planner_catalogue
from amoeba_bullet.summary import markdown_table, summarise
from planner import PlannerParams, make_planner
from planner.planar_world import run_episode
from planner.scenarios import SCENARIOS

SEEDS = 3
MAX_DECISIONS = 120
PLANNERS = ("shape-shifting", "shape-shifting-no-memory", "fixed")
# the memory matters only after a reconfiguration led into a dead end: Fig. 11
PLANNERS_FOR = {"fig9": ("shape-shifting", "fixed"), "fig10": ("shape-shifting", "fixed"),
                "fig11": PLANNERS}
catalogue = planner_catalogue(names=("T", "d"))  # the URDF's two shapes, as in notebooks 4-7
params = PlannerParams()

# %% [markdown]
# ## Planar runs over seeds
#
# One function runs every planner on one scenario for every seed and returns the
# `EpisodeRecord`s; the table gives the success rate and, over the runs that reached the
# goal, the mean and standard deviation of the path length and the boundary-following
# decisions.

# %%
def sweep(scenario, planners=PLANNERS, seeds=range(SEEDS), max_decisions=MAX_DECISIONS):
    """{planner: [EpisodeRecord per seed]} for one scenario."""
    out = {}
    for name in planners:
        out[name] = []
        for seed in seeds:
            planner = make_planner(name, catalogue, params, seed=seed)
            out[name].append(run_episode(scenario.world(), planner, scenario.start_pose,
                                         scenario.goal, max_decisions=max_decisions))
    return out


def stats(records):
    reached = [r for r in records if r.status == "reached"]
    lengths = np.array([r.path_length_m for r in reached])
    bf = np.array([r.boundary_following_decisions for r in reached])
    return {"success": len(reached) / len(records),
            "path": (lengths.mean(), lengths.std()) if len(reached) else (np.nan, np.nan),
            "bf": bf.mean() if len(reached) else np.nan}


scenarios = {key: SCENARIOS[key]() for key in ("fig9", "fig10", "fig11")}
results = {key: sweep(scenario, PLANNERS_FOR[key]) for key, scenario in scenarios.items()}
rows = ["| figure | planner | success | path (m) | boundary-following decisions |",
        "|---|---|---|---|---|"]
table = {}
for key, by_planner in results.items():
    for name, records in by_planner.items():
        s = table[key, name] = stats(records)
        path = (f"{s['path'][0]:.1f} ± {s['path'][1]:.1f}" if s["success"] else "-")
        bf = f"{s['bf']:.1f}" if s["success"] else "-"
        rows.append(f"| {key} | {name} | {s['success']:.0%} | {path} | {bf} |")
display(Markdown("\n".join(rows)))

# %% [markdown]
# One panel per scenario and planner, every seed's path in it (thin lines, one colour per
# seed), so each panel stays readable:

# %%
fig, axes = plt.subplots(len(scenarios), len(PLANNERS), figsize=(12, 9))
for row, (key, scenario) in zip(axes, scenarios.items(), strict=True):
    for ax, name in zip(row, PLANNERS, strict=True):
        if name not in results[key]:
            ax.axis("off")
            continue
        for poly in scenario.polygons:
            ax.add_patch(Polygon(poly, closed=True, facecolor="0.6", edgecolor="0.3"))
        for seed, record in enumerate(results[key][name]):
            ax.plot(*record.path.T, lw=1.1, color=f"C{seed}", alpha=0.85,
                    ls="-" if record.status == "reached" else ":")
        ax.plot(*scenario.start_pose[:2], "o", mfc="w", mec="k")
        ax.plot(*scenario.goal, "*", ms=12, color="gold", mec="k")
        ax.set_xlim(scenario.bounds[0::2])
        ax.set_ylim(scenario.bounds[1::2])
        ax.set_aspect("equal")
        s = table[key, name]
        ax.set_title(f"{key}, {name}: {s['success']:.0%} reached", fontsize=9)
fig.suptitle(f"{SEEDS} seeds per panel (dotted: did not reach the goal)")
fig.tight_layout()
plt.show()

# %% [markdown]
# The claims, as checks on these numbers. Fig. 9: both reach the goal, the shape-shifting
# path is shorter. Fig. 10: the fixed "T" robot never reaches the goal (the room's only
# door fits "d" alone), the shape-shifting one does. Fig. 11: with the memory the robot
# reaches the goal at least as often as without it. Over so few seeds the numbers move with
# every seed and every change of the planner: a reproduction reports them with their
# spread (the table above), not one run.

# %%
assert table["fig9", "shape-shifting"]["path"][0] < table["fig9", "fixed"]["path"][0]
assert table["fig10", "fixed"]["success"] == 0.0
assert table["fig10", "shape-shifting"]["success"] > 0.0
assert (table["fig11", "shape-shifting"]["success"]
        >= table["fig11", "shape-shifting-no-memory"]["success"])
for name in ("shape-shifting", "shape-shifting-no-memory"):
    s = table["fig11", name]
    print(f"fig11 {name:25s} success {s['success']:.0%}, boundary following {s['bf']:.1f}")

# %% [markdown]
# ### Fig. 10(b): the distance to the goal along the run
#
# `EpisodeRecord.goal_distance` is $D_{rG}$ after every step. The fixed robot circles outside
# the room; the shape-shifting one first escapes the U trap by boundary following, then
# passes the door in "d".

# %%
fig, ax = plt.subplots(figsize=(8, 3.4))
for name, colour in (("shape-shifting", "tab:blue"), ("fixed", "tab:red")):
    record = results["fig10"][name][0]
    ax.plot(record.goal_distance, color=colour, label=f"{name} ({record.status})")
ax.set_xlabel("decision")
ax.set_ylabel("$D_{rG}$ (m)")
ax.set_title("Fig. 10(b), seed 0")
ax.grid(alpha=0.3)
ax.legend()
plt.show()

# %% [markdown]
# ## The same study with `batch`
#
# `amoeba-bullet batch sweep.yaml --out DIR` runs a sweep of scenes x planners x seeds x
# parameter grids in parallel worker processes and appends each run's result to
# `DIR/results.jsonl` (a resumed batch skips the runs already there). Here it runs from
# Python on the `narrow-passage` preset (the Fig. 9 situation as a scene file) in the planar
# engine, with one worker (four short runs do not pay for starting a second process);
# `engine: bullet` runs the same sweep in physics.

# %%
spec = batch.check_spec({"scenes": ["narrow-passage"], "planners": ["shape-shifting", "fixed"],
                         "seeds": 2, "engine": "planar", "max_decisions": 150,
                         "workers": 1})
out_dir = Path(tempfile.mkdtemp(prefix="amoeba-batch-"))
summary = batch.run_batch(spec, out_dir, progress=False)
lines = [json.loads(line) for line in (out_dir / "results.jsonl").read_text().splitlines()]
print(f"{len(lines)} runs in {out_dir / 'results.jsonl'}")
display(Markdown(markdown_table(summarise(lines))))

# %%
by_planner = {name: [r for r in lines if r["planner"] == name] for name in spec["planners"]}
fig, ax = plt.subplots(figsize=(6, 3.2))
ax.boxplot([[r["path_length_m"] for r in by_planner[name] if r["status"] == "reached"] or
            [np.nan] for name in spec["planners"]], tick_labels=spec["planners"])
ax.set_ylabel("path length (m)")
ax.set_title(f"narrow-passage, planar, {len(spec['seeds'])} seeds (batch)")
plt.show()

# %% [markdown]
# ## The study's summary
#
# `amoeba-bullet study` runs such batches on many generated buildings and the presets, in
# both engines, and summarises each planner by functions of `amoeba_bullet.study`:
# `planner_rows` (success counted where the oracle reaches the goal, in the planner's own
# shape for a fixed-shape planner; path / oracle over the reached runs), `markdown` (the
# table) and `figures` (a success bar chart and a path-ratio box plot). The same functions
# on the batch above:

# %%
rows = study.planner_rows(lines)
display(Markdown(study.markdown(rows, "narrow-passage, planar (the batch above)")))
study_files = study.figures({"planar": rows}, out_dir)
display(Image(filename=str(out_dir / study_files["success"]), width=560))
for row in rows:
    assert row["ratio_min"] >= 0.95 or not row["ratios"], row  # never much below the oracle

# %% [markdown]
# The full study of the repository (`docs/results/results.md`, regenerated with the
# command its first paragraph gives) is too long to run in a notebook; its planar table,
# read from the file:

# %%
full_study = Path("..") / "docs" / "results" / "results.md"
study_text = full_study.read_text()
display(Markdown(study_text.split("### bullet engine")[0].split("\n", 2)[2]))

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** What fraction of the shape-shifting runs reached the goal on Fig. 10?
# Compute it from `results`.

# %%
def check_success_rate(answer):
    """Exercise 1: the success rate (0..1) of "shape-shifting" on fig10 over the seeds."""
    if answer is None:
        print("check_success_rate: not answered yet")
        return
    records = results["fig10"]["shape-shifting"]
    expected = sum(r.status == "reached" for r in records) / len(records)
    assert abs(float(answer) - expected) < 1e-9, (
        f"{answer}: count the records whose status is 'reached', divide by {len(records)}")
    print("check_success_rate: correct")


answer = None  # your answer
check_success_rate(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# records = results["fig10"]["shape-shifting"]
# answer = np.mean([r.status == "reached" for r in records])
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
records = results["fig10"]["shape-shifting"]
answer = np.mean([r.status == "reached" for r in records])
check_success_rate(answer)

# %% [markdown]
# **Exercise 2.** In the batch on `narrow-passage`, which planner has the shorter mean path
# over its runs that reached the goal? Give its name, computed from `lines`.

# %%
def check_shorter(answer):
    """Exercise 2: the planner of the batch with the shorter mean successful path."""
    if answer is None:
        print("check_shorter: not answered yet")
        return
    means = {name: np.mean([r["path_length_m"] for r in rows if r["status"] == "reached"]
                           or [np.inf]) for name, rows in by_planner.items()}
    assert answer in means, f"{answer!r} is not one of {sorted(means)}"
    assert answer == min(means, key=means.get), (
        f"{answer!r}: its mean is {means[answer]:.1f} m, the other's is shorter")
    print("check_shorter: correct")


answer = None  # your answer
check_shorter(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# means = {name: np.mean([r["path_length_m"] for r in rows if r["status"] == "reached"])
#          for name, rows in by_planner.items()}
# answer = min(means, key=means.get)
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
means = {name: np.mean([r["path_length_m"] for r in rows if r["status"] == "reached"])
         for name, rows in by_planner.items()}
answer = min(means, key=means.get)
check_shorter(answer)

# %% [markdown]
# ## What to try next
#
# - Raise `SEEDS` to 20 and `MAX_DECISIONS` to 600: do the spreads shrink, do the claims hold?
# - Add a parameter grid to the batch, `"params": {"c3": [8, 16, 24]}`, and compare the rows.
# - Sweep generated buildings: `"generator_seeds": [3, 4, 5]` instead of `"scenes"`.
# - Run a small study yourself: `amoeba-bullet study --out out/study --buildings 3
#   --bullet-buildings 1` (or `study.run_study` with a `study.StudyPlan`).
# - `benchmarks/bench_planner.py` is the project's own 20-seed version of this table.
