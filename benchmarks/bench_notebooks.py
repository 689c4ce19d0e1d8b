"""CPU time of each tutorial notebook, executed headless as `make notebooks` does (prints a
table; not a test).

The course's budget: each notebook within 60 s of CPU (its kernel and the processes it ran
and waited for, such as a batch's workers), all ten within 6 min. CPU rather than wall
time, so that other work on the machine changes the figures little; the wall time is
printed too. tests/test_notebooks.py executes the same notebooks and checks what they
show, not how long they take.

Run: .venv/bin/python benchmarks/bench_notebooks.py [NN ...]
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "notebooks"))

import book  # noqa: E402  (notebooks/book.py)

NOTEBOOK_BUDGET_S = 60.0
"""CPU one notebook may use, s."""
COURSE_BUDGET_S = 360.0
"""CPU all of them may use together, s."""
CPU_CELL = "import os as _os\nprint(f'kernel CPU {sum(_os.times()[:4]):.2f} s')"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="notebook prefixes (e.g. 01 07); default all")
    args = parser.parse_args(argv)
    total = 0.0
    print(f"{'notebook':34s} {'CPU s':>7s} {'wall s':>7s}  budget {NOTEBOOK_BUDGET_S:.0f} s")
    for source in book.sources(args.names):
        t0 = time.perf_counter()
        nb = book.execute_notebook(source, extra_cells=[CPU_CELL])
        wall = time.perf_counter() - t0
        cpu = float(re.search(r"kernel CPU ([0-9.]+) s",
                              nb.cells[-1].outputs[0]["text"]).group(1))
        total += cpu
        flag = "" if cpu < NOTEBOOK_BUDGET_S else "  OVER"
        print(f"{source.name:34s} {cpu:7.1f} {wall:7.1f}  {cpu / NOTEBOOK_BUDGET_S:5.0%}{flag}",
              flush=True)
    flag = "" if total < COURSE_BUDGET_S else "  OVER"
    print(f"{'all':34s} {total:7.1f} {'':7s}  {total / COURSE_BUDGET_S:5.0%} of "
          f"{COURSE_BUDGET_S:.0f} s{flag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
