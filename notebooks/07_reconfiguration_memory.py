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
# # 7. Reconfiguration Memory (Table I, Fig. 11)
#
# Changing shape to pass a narrow space can lead into a dead end. The fourth state of the
# paper's Fig. 3 remembers every reconfiguration into a narrow-space shape as a row of a
# table (its **Table I**),
#
# $$m_{ei} = (P_{mi},\; C_{mi},\; \eta_{mi}),$$
#
# where it was made ($P_{mi}$), into which shape (its binary code $C_{mi}$: "T" = 00,
# "d" = 01) and whether the robot has come back there ($\eta_{mi}$). Two rules use it:
#
# - **rule 1**: on a deadlock DL at $q$ with $d_P = |q - P_{mi}| < l$, $P_{mi}$ becomes the
#   temporary target; once $d_{rn} = |q - P_{mi}| < \delta$ the goal switches back to G and
#   $\eta_{mi} = 1$;
# - **rule 2**: where $\eta_{mi} = 1$, the robot does not reconfigure again but takes
#   another path.
#
# The paper's **Fig. 11** shows it: a gap only "d" fits opens into a closed pocket; the
# robot that went in returns to $P_{m1}$ and goes round. This notebook runs that scenario
# with and without the memory, shows the table filling up decision by decision, and
# measures the memory over a few seeds.

# %%
import matplotlib.pyplot as plt
import numpy as np
from course_figures import draw_path, draw_world, run, state_legend
from IPython.display import Markdown, display
from matplotlib.patches import Circle

from amoeba_bullet.simulation import planner_catalogue
from planner import PlannerParams
from planner.memory import MemoryEntry, MemoryTable
from planner.scenarios import SCENARIOS

catalogue = planner_catalogue(names=("T", "d"))  # the URDF's shapes, as in notebooks 1-6
params = PlannerParams()
print(f"l = {params.memory_radius_m} m, delta = {params.memory_arrival_m} m; codes:",
      {name: catalogue[name].code for name in ("T", "d")})
assert (catalogue["T"].code, catalogue["d"].code) == ("00", "01")  # Table I's codes

# %% [markdown]
# ## 1. Fig. 11 with and without the memory
#
# Rule 1 fires only in some runs (a randomised method), so we take the first seed whose
# run returns to the memory. `run` and `draw_path` come from `course_figures.py`, next to
# the notebooks (notebook 6 introduced them).

# %%
fig11 = SCENARIOS["fig11"]()
memory_seed = next((seed for seed in range(12)
                    if run("shape-shifting", fig11, catalogue, params, seed, 200)[1]
                    .memory_returns > 0), 0)
print("seed", memory_seed)
tables = []  # the memory table after each decision of the run with the memory
memory_runs = {name: run(name, fig11, catalogue, params, seed=memory_seed,
                         after_decision=(lambda planner, _: tables.append(
                             planner.memory.as_rows())) if name == "shape-shifting" else None)
               for name in ("shape-shifting", "shape-shifting-no-memory")}
planner_m, record_m = memory_runs["shape-shifting"]
for t in record_m.transitions:
    print(f"decision {t.decision_index:3d}: {t.from_state.value} -> {t.to_state.value}"
          f" ({t.reason}) at ({t.position[0]:.2f}, {t.position[1]:.2f})")
print("Reconfiguration Memory table:")
for row in planner_m.memory.as_rows():
    print(f"  P_mi = ({row['P_mi'][0]:.2f}, {row['P_mi'][1]:.2f})  C_mi = {row['C_mi']} "
          f"({row['configuration']})  eta_mi = {row['eta_mi']}  stored at decision "
          f"{row['decision']}")
for name, (_, record) in memory_runs.items():
    print(f"{name:25s} {record.status}, path {record.path_length_m:.1f} m, "
          f"{record.memory_returns} memory returns, "
          f"{record.boundary_following_decisions} boundary-following decisions")

fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
for ax, (name, (planner, record)) in zip(axes, memory_runs.items(), strict=True):
    draw_world(ax, fig11)
    draw_path(ax, record)
    for row in planner.memory.as_rows():
        ax.plot(*row["P_mi"], "s", ms=11, mfc="none", mec="purple", mew=2)
        ax.add_patch(Circle(row["P_mi"], params.memory_radius_m, fill=False, ls=":",
                            ec="purple"))
    ax.set_title(f"{name}: {record.status}, {record.path_length_m:.1f} m")
state_legend(axes[0])
plt.show()

# %% [markdown]
# The purple square marks each $P_{mi}$, where the robot changed into "d"; the dotted
# circle is the radius $l$. The table above is the paper's Table I at the end of the run:
# one row per reconfiguration, $\eta_{mi} = 1$ once the robot came back. A deadlock (in
# "T": a reversal while squeezing through in "d" is no dead end) within $l$ of a $P_{mi}$
# makes it the temporary target (purple, `memory_return`, rule 1); arrived there,
# $\eta_{mi} = 1$ and the robot may not reconfigure there again (rule 2), so it follows the
# wall round. Without the memory (right) nothing stops it from going back into the pocket.

# %% [markdown]
# ## 2. The table filling up
#
# `run` called a function after each decision of the run above (`after_decision`), which
# kept a copy of the memory table: here it is after each state change.

# %%
def table_markdown(rows):
    lines = ["| P_mi (m) | C_mi | configuration | eta_mi | stored at decision |",
             "|---|---|---|---|---|"]
    lines += [f"| ({r['P_mi'][0]:.2f}, {r['P_mi'][1]:.2f}) | {r['C_mi']} | {r['configuration']} "
              f"| {r['eta_mi']} | {r['decision']} |" for r in rows]
    return "\n".join(lines) if rows else "(empty)"


parts = [f"**after decision {t.decision_index}** ({t.from_state.value} -> "
         f"{t.to_state.value}, {t.reason}):\n\n{table_markdown(tables[t.decision_index])}"
         for t in record_m.transitions]
display(Markdown("\n\n".join(parts)))
assert len(tables) == len(record_m.decision_list)
assert tables[-1] == planner_m.memory.as_rows()

# %% [markdown]
# A row appears when the robot changes into "d" (EV); its $\eta_{mi}$ turns to 1 when a
# return by rule 1 arrives at $P_{mi}$.
#
# ## 3. Over seeds
#
# One seed shows one run. Over a few seeds (notebook 9 does this at scale with `batch`):
# %%
seed_means = {}
for name in ("shape-shifting", "shape-shifting-no-memory", "fixed"):
    rows = [memory_runs[name][1] if seed == memory_seed and name in memory_runs  # run above
            else run(name, fig11, catalogue, params, seed=seed)[1] for seed in range(3)]
    reached = [r for r in rows if r.status == "reached"]
    lengths = [r.path_length_m for r in reached]
    mean = f"{np.mean(lengths):.1f} m" if lengths else "n/a"
    print(f"fig11 {name:25s} reached {len(reached)}/{len(rows)}, mean path {mean}")
    seed_means[name] = np.mean(lengths) if lengths else np.inf
assert seed_means["fixed"] <= min(seed_means.values())

# %% [markdown]
# On this scenario a fixed "T" robot is never tempted into the pocket and goes straight
# round the wall, so its path is the shortest (checked above): the memory does not make the
# shape-shifting robot better than a fixed one here; at best it limits the cost of a
# reconfiguration that led into a dead end. On Fig. 9 (notebook 6) the reconfiguration
# itself shortens the path.


# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** In the run with the memory (`planner_m`), how many rows of the table have
# $\eta_{mi} = 1$?

# %%
def check_returned_rows(answer):
    """Exercise 1: the rows of planner_m's memory table with eta_mi = 1."""
    if answer is None:
        print("check_returned_rows: not answered yet")
        return
    expected = sum(1 for entry in planner_m.memory if entry.eta == 1)
    assert int(answer) == expected, (
        f"{answer}: the table has {len(planner_m.memory)} rows; count those with eta_mi = 1")
    print("check_returned_rows: correct")


answer = None  # your answer
check_returned_rows(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = sum(row["eta_mi"] == 1 for row in planner_m.memory.as_rows())
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = sum(row["eta_mi"] == 1 for row in planner_m.memory.as_rows())
check_returned_rows(answer)

# %% [markdown]
# **Exercise 2.** Rule 1 by hand. The table below holds two reconfigurations, at (2, 0) and
# then at (8, 0), neither returned to yet. The robot deadlocks at (5.5, 1.0). Which
# $P_{mi}$ does rule 1 make the temporary target (with the default $l$)? Give it as a pair,
# or `()` if none; then compare with `table.return_target`.

# %%
table = MemoryTable()
for i, xy in enumerate(((2.0, 0.0), (8.0, 0.0))):
    table.store(MemoryEntry(position=xy, code=catalogue["d"].code, configuration="d",
                            from_configuration="T", decision_index=10 * (i + 1)))
deadlock_xy = (5.5, 1.0)


def check_return_target(answer):
    """Exercise 2: the P_mi rule 1 picks for a deadlock at deadlock_xy, or () for none."""
    if answer is None:
        print("check_return_target: not answered yet")
        return
    entry = table.return_target(deadlock_xy, params.memory_radius_m)
    expected = () if entry is None else tuple(entry.position)
    assert tuple(answer) == expected, (
        f"{answer}: the newest row not yet returned to (eta = 0) with |q - P_mi| < l")
    print("check_return_target: correct")


answer = None  # your answer
check_return_target(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# near = [e for e in table if e.eta == 0
#         and np.hypot(*np.subtract(e.position, deadlock_xy)) < params.memory_radius_m]
# answer = tuple(near[-1].position) if near else ()
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
near = [e for e in table if e.eta == 0
        and np.hypot(*np.subtract(e.position, deadlock_xy)) < params.memory_radius_m]
answer = tuple(near[-1].position) if near else ()
check_return_target(answer)

# %% [markdown]
# ## What to try next
#
# - Shrink the radius $l$: `params.replace(l=1.0)`; does rule 1 still fire on Fig. 11?
# - Run `"shape-shifting-no-memory"` and `"shape-shifting"` over more seeds
#   (`range(12)`): how often does the memory shorten the path?
# - Make the pocket deeper (`SCENARIOS["fig11"](pocket_depth_m=4.5)`, or a narrower gap) and
#   see whether the return still pays.
# - Next notebook: the yardstick (the oracle) and the classic planners (Bug2, APF).
