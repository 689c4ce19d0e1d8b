"""Tables over many runs: success rate, path length, ratio to the oracle, reconfigurations and
boundary following per planner (a batch: per scene, planner and grid point), mean and
spread; written as markdown and CSV."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

COLUMNS = ("planner", "runs", "success_rate", "path_length_m", "path_length_std_m",
           "oracle_ratio", "oracle_ratio_std", "reconfigurations", "reconfigurations_std",
           "boundary_following", "boundary_following_std", "decisions", "wall_time_s")


def _stats(values: list[float]) -> tuple[float, float]:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    if not vals:
        return math.nan, math.nan
    return float(np.mean(vals)), float(np.std(vals))


def _params_label(grid) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted((grid or {}).items()))


def _group_value(result: dict, field: str) -> str:
    if field == "grid":
        return _params_label(result.get("grid"))
    if field == "scene_label":  # lines written before the label existed: the scene name
        return str(result.get("scene_label", result.get("scene")))
    return str(result.get(field))


def summarise(results: list[dict], by: str | tuple[str, ...] = "planner") -> list[dict]:
    """One row per value of ``by`` (default: planner), or per combination of the fields in
    a tuple such as ``("scene_label", "planner", "grid")`` (a batch: one row per scene,
    planner and grid point; the rows then also carry ``scene`` and ``params``). Path
    lengths and oracle ratios are over the runs that reached the goal."""
    fields = (by,) if isinstance(by, str) else tuple(by)
    groups: dict[tuple, list[dict]] = {}
    for r in results:
        groups.setdefault(tuple(_group_value(r, f) for f in fields), []).append(r)
    rows = []
    for key, rs in groups.items():
        labels = dict(zip(fields, key, strict=True))
        name = labels.get("planner", key[0])
        ok = [r for r in rs if r["status"] == "reached"]
        pl = _stats([r["path_length_m"] for r in ok])
        ratio = _stats([r["path_length_m"] / r["oracle_length_m"] for r in ok
                        if r.get("oracle_length_m")])
        rc = _stats([float(len(r["reconfigurations"])) for r in rs])
        bf = _stats([float(r["boundary_following_decisions"]) for r in rs])
        rows.append({
            "planner": name, "runs": len(rs), "success_rate": len(ok) / len(rs),
            "path_length_m": pl[0], "path_length_std_m": pl[1],
            "oracle_ratio": ratio[0], "oracle_ratio_std": ratio[1],
            "reconfigurations": rc[0], "reconfigurations_std": rc[1],
            "boundary_following": bf[0], "boundary_following_std": bf[1],
            "decisions": _stats([float(r["decisions"]) for r in rs])[0],
            "wall_time_s": _stats([float(r["wall_time_s"]) for r in rs])[0],
        })
        if "scene_label" in labels:
            rows[-1]["scene"] = labels["scene_label"]
        if "grid" in labels:
            rows[-1]["params"] = labels["grid"]
    return rows


def _fmt(v) -> str:
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.3f}"
    return str(v)


def _label_columns(rows: list[dict]) -> list[str]:
    """The grouping columns the rows carry (a batch's scene and params)."""
    return [c for c in ("scene", "params") if any(c in r for r in rows)]


def markdown_table(rows: list[dict]) -> str:
    extra = _label_columns(rows)
    head = ("| " + "".join(f"{c} | " for c in extra)
            + "planner | runs | success | path length (m) | / oracle | reconfigurations "
            "| boundary-following decisions |")
    lines = [head, "|" + "---|" * len(extra) + "---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        labels = "".join(f"{r.get(c, '') or '-'} | " for c in extra)
        lines.append(
            f"| {labels}{r['planner']} | {r['runs']} | {r['success_rate']:.0%} "
            f"| {_fmt(r['path_length_m'])} ± {_fmt(r['path_length_std_m'])} "
            f"| {_fmt(r['oracle_ratio'])} ± {_fmt(r['oracle_ratio_std'])} "
            f"| {_fmt(r['reconfigurations'])} ± {_fmt(r['reconfigurations_std'])} "
            f"| {_fmt(r['boundary_following'])} ± {_fmt(r['boundary_following_std'])} |")
    return "\n".join(lines) + "\n"


def write_summary(rows: list[dict], out_dir: Path, stem: str = "summary") -> dict:
    """Write ``stem.md`` and ``stem.csv`` into ``out_dir``; returns their paths."""
    out_dir = Path(out_dir)
    md = out_dir / f"{stem}.md"
    md.write_text(markdown_table(rows), encoding="utf-8")
    path_csv = out_dir / f"{stem}.csv"
    with path_csv.open("w", newline="", encoding="utf-8") as f:
        columns = _label_columns(rows) + list(COLUMNS)
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in columns})
    return {"markdown": md, "csv": path_csv}
