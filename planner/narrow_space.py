"""Accessibility to Narrow Space (paper III.B, eq. (8) and the reconfiguration constraint).

Generalised from T -> d to any catalogue: for a candidate the current shape X cannot take
because obstacles are closer than d_s on *both* sides (the environmental variation, EV), the
other shapes Y are tried in preference order (travelling first, then widest first); the first Y
that satisfies the constraint keeps the candidate with D_k = (d_YLk(1) + d_YRk(1)) / 2.
"""

from __future__ import annotations

import numpy as np

from planner.footprint import Footprint, FootprintCatalogue
from planner.geometry import footprint_clearance, points_in_region, side_clearances
from planner.params import PlannerParams
from planner.reaching_goal import Candidates, motion_admissible


def region_size(footprint: Footprint, params: PlannerParams) -> tuple[float, float]:
    """(l_A, b_A) of the region A_d ahead of the candidate (eq. 8), at the lower bounds:
    l_A = l_Y + d_s and b_A = b_Y, m."""
    return footprint.length_m + params.safe_distance_m, footprint.width_m  # eq. (8)


def both_sides_blocked(left_m: np.ndarray, right_m: np.ndarray,
                       params: PlannerParams) -> np.ndarray:
    """Line 1 of the constraint: d_XLk(1) < d_s and d_XRk(1) < d_s, (K,) bool (with the
    ``narrow_side_margin_m`` added to d_s on both sides)."""
    limit = params.safe_distance_m + params.narrow_side_margin_m
    return (left_m < limit) & (right_m < limit)


def shape_fits(points: np.ndarray, position: np.ndarray, heading: float,
               cand_positions: np.ndarray, cand_headings: np.ndarray, turns: np.ndarray,
               footprint: Footprint, params: PlannerParams,
               motion_headings: np.ndarray | None = None,
               reconfigure_from: Footprint | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Line 2 of the constraint for a desired shape Y at each candidate.

    Y passes when d_YLk(1) + d_YRk(1) >= d_s and no point is in A_d (the paper), and -- so
    that the safety invariant holds -- each side keeps more than d_s and the whole motion
    (reconfigure at q_{i-1} from ``reconfigure_from``, turn, drive) is admissible.

    ``cand_headings`` are the body headings at the candidates; ``motion_headings`` (default
    the same) orient the region A_d ahead of them.

    Returns:
        (ok (K,) bool, D_k = (d_YLk(1) + d_YRk(1)) / 2 (K,) m).
    """
    if motion_headings is None:
        motion_headings = cand_headings
    left, right = side_clearances(points, cand_positions, cand_headings, footprint,
                                  params.clearance_metric)
    paper_ok = left + right >= params.safe_distance_m
    l_a, b_a = region_size(footprint, params)
    region_free = ~points_in_region(points, cand_positions, motion_headings, l_a, b_a)
    _, motion_ok = motion_admissible(points, position, heading, cand_positions, cand_headings,
                                     turns, footprint, params, reconfigure_from)
    ok = paper_ok & region_free & motion_ok
    with np.errstate(invalid="ignore"):
        d_k = 0.5 * (left + right)
    return ok, d_k


def narrow_space_options(points: np.ndarray, position: np.ndarray, heading: float,
                         cand: Candidates, current: Footprint, admissible: np.ndarray,
                         catalogue: FootprintCatalogue, allowed: list[str],
                         params: PlannerParams, actual: str | None = None
                         ) -> tuple[np.ndarray, np.ndarray]:
    """For each candidate abolished for the current shape X with both sides blocked, the first
    shape Y (in ``allowed`` order) that passes the constraint. ``actual`` is the shape the
    robot is in (default ``current``); a Y different from it is a reconfiguration.

    Returns:
        (configuration name per candidate or "" (K,) object array, D_k (K,) m, nan if none).
    """
    k = len(cand.positions)
    names = np.full(k, "", dtype=object)
    d_k = np.full(k, np.nan)
    if not allowed:
        return names, d_k
    left, right = side_clearances(points, cand.positions, cand.body_headings, current,
                                  params.clearance_metric)
    todo = np.flatnonzero(~admissible & both_sides_blocked(left, right, params))
    for name in allowed:
        if len(todo) == 0:
            break
        fp = catalogue[name]
        source = catalogue[actual] if actual is not None else current
        ok, dy = shape_fits(points, position, heading, cand.positions[todo],
                            cand.body_headings[todo], cand.turns[todo], fp, params,
                            cand.headings[todo], None if source.name == name else source)
        names[todo[ok]] = name
        d_k[todo[ok]] = dy[ok]
        todo = todo[~ok]
    return names, d_k


def can_change_back(points: np.ndarray, position: np.ndarray, heading: float,
                    travelling: Footprint, params: PlannerParams, margin_m: float) -> bool:
    """The change-back condition: the travelling shape placed at the current pose has a
    clearance >= d_s + ``margin_m`` (our reading of "d_YLk(1) >= d_s and d_YRk(1) >= b_d":
    there is room on both sides for the wider shape)."""
    d = footprint_clearance(points, position, np.array([heading]), travelling,
                            params.clearance_metric)[0]
    return bool(d >= params.safe_distance_m + margin_m)
