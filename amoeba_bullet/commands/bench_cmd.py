"""``amoeba-bullet bench``: the simulator's speed figures, printed and written as JSON."""

from __future__ import annotations

import argparse
import json

EPILOG = """examples:
  amoeba-bullet bench --quick                  # the smoke-test size, well under a minute
  amoeba-bullet bench --json out/bench.json    # the full figures (several minutes)

every figure is repeated and printed as median (min .. max) over the repeats:
  physics_rtf          simulated s per wall s, the robot driving a fixed route through a
                       fixed generated building (physics_rtf_cpu: per CPU s of this process)
  step_ms              wall time of one stepSimulation on that route
  loop_overhead_ratio  a whole bullet-engine run over its time inside stepSimulation
  scan_ms, scan_wrapper_ratio  scan() and scan() / raw rayTestBatch on the same rays,
                       planar 360 and the simulation's 10 x 360 scanner, on the robot
  plan_ms              median decide() at 360 points, c3 = 16, per planner
  planar_decisions_per_s  whole planar-engine runs, one core, per planner
  batch_speedup_2_workers  amoeba-bullet batch with 2 workers over 1, a small bullet sweep
  rss_growth_mb_per_100_runs  resident memory growth over bullet runs sharing one world
Other processes on the machine slow the wall-clock figures; the CPU-time ones and the
ratios of interleaved repeats are steadier.
"""


def register(sub) -> None:
    ap = sub.add_parser(
        "bench", help="measure the simulator's speed (physics, loop, scans, planning, batch)",
        description="Measure physics real-time factor, the loop's overhead over the physics, "
        "scan and planning times, planar throughput, batch scaling and memory growth; print "
        "them and optionally write them as JSON.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="few repeats and short runs (a smoke test, well under a minute)")
    ap.add_argument("--json", default=None, metavar="FILE",
                    help="also write every figure with its repeats to FILE (.json)")
    ap.set_defaults(func=run)


def run(args) -> int:
    from amoeba_bullet.bench import BenchSettings, format_figures, run_bench
    from amoeba_bullet.run_output import atomic_write_text, prepare_out_file

    path = prepare_out_file(args.json, (".json",), "--json") if args.json else None
    settings = BenchSettings.quick_settings() if args.quick else BenchSettings.full()

    def report(group: str, figures: dict) -> None:
        print(f"{group}:", flush=True)
        for line in format_figures(figures):
            print(line, flush=True)

    result = run_bench(settings, report)
    print(f"bench took {result['bench_wall_s']} s", flush=True)
    if path is not None:
        atomic_write_text(path, json.dumps(result, indent=2) + "\n")
        print(f"wrote {path}")
    return 0
