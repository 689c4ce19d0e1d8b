"""Reaching The Goal (paper III.A, eqs. (1)-(7)).

Candidate generation, the candidates' clearance D_k and admissibility, the cost f and the
eq. (7) perturbation. All functions are vectorised over the c3 candidates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.footprint import Footprint
from planner.geometry import (
    Placement,
    PointView,
    body_heading,
    box_excess,
    footprint_clearance,
    min_box_distance,
    placed,
    turn_is_clear,
    wrap_angle,
)
from planner.params import PlannerParams


@dataclass
class Candidates:
    """The c3 candidate positions x_i(k) of one decision.

    Attributes:
        positions: (c3, 2) m. headings: motion directions theta_k, (c3,) rad.
        body_headings: the robot's heading at each candidate, theta_k or theta_k + pi (it
            drives forwards or backwards, whichever needs the smaller turn), (c3,) rad.
        turns: signed turn in place from the current heading, (c3,) rad.
        directions: +1 driving forwards, -1 backwards, (c3,).
        step_m: lambda after eq. (3), m. nearest_m: min |q_{i-1} - p_j|, m (inf if none).
    """

    positions: np.ndarray
    headings: np.ndarray
    body_headings: np.ndarray
    turns: np.ndarray
    directions: np.ndarray
    step_m: float
    nearest_m: float


def nearest_distance(points: np.ndarray | PointView, position: np.ndarray) -> float:
    """min_j |q_{i-1} - p_j|, m (inf without points)."""
    if len(points) == 0:
        return math.inf
    if isinstance(points, PointView):
        if points.origin[0] == position[0] and points.origin[1] == position[1]:
            return float(points.dist[0])
        points = points.points
    dx = points[:, 0] - position[0]
    dy = points[:, 1] - position[1]
    return math.sqrt(float((dx * dx + dy * dy).min()))


def step_length(nearest_m: float, goal_distance_m: float, params: PlannerParams,
                rng: np.random.Generator) -> float:
    """lambda of eq. (2), bounded to [min_step, max_step], then clipped by eq. (3), m."""
    u = rng.random()
    if math.isfinite(nearest_m):
        lam = params.step_gain * nearest_m + params.step_disturbance * nearest_m * (2 * u - 1)
    else:
        lam = params.max_step_m
    lam = min(max(lam, params.min_step_m), params.max_step_m)  # eq. (2), bounded
    return min(lam, goal_distance_m)  # eq. (3)


_SPREAD: dict[int, np.ndarray] = {}
"""(k - 1) 2 pi / c3, k = 1..c3, per c3 (as a running sum of the steps), rad."""


def candidate_headings(heading: float, params: PlannerParams,
                       rng: np.random.Generator) -> np.ndarray:
    """theta_k, k = 1..c3 (eq. 2): theta_1 is the current heading plus the c4 disturbance,
    each next one 2 pi / c3 further plus its own disturbance. Returns (c3,) rad."""
    c3 = int(params.candidate_count)
    noise = (math.pi / params.heading_disturbance_divisor) * (2 * rng.random(c3) - 1)
    spread = _SPREAD.get(c3)
    if spread is None:
        steps = np.full(c3, 2 * math.pi / c3)
        steps[0] = 0.0
        spread = _SPREAD[c3] = np.cumsum(steps)
    return heading + spread + noise  # eq. (2)


def generate_candidates(points: np.ndarray, position: np.ndarray, heading: float,
                        target: np.ndarray, params: PlannerParams,
                        rng: np.random.Generator) -> Candidates:
    """Eqs. (1)-(3): x_i(k) = q_{i-1} + (lambda, theta_k) in polar form."""
    nearest = nearest_distance(points, position)
    goal_distance = float(np.hypot(target[0] - position[0], target[1] - position[1]))
    lam = step_length(nearest, goal_distance, params, rng)
    theta = candidate_headings(heading, params, rng)
    positions = position[None, :] + lam * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    body, turns, direction = body_heading(np.atleast_1d(theta), heading)
    return Candidates(positions, np.atleast_1d(wrap_angle(theta)), body, turns, direction, lam,
                      nearest)


def append_candidates(cand: Candidates, positions: np.ndarray, heading: float) -> Candidates:
    """The candidates with extra positions appended, each reached straight from q_{i-1}
    (forwards or backwards, whichever needs the smaller turn from ``heading``), such as the
    narrow-space gap probes."""
    start = cand.positions[0] - cand.step_m * np.array([math.cos(cand.headings[0]),
                                                         math.sin(cand.headings[0])])
    theta = np.arctan2(positions[:, 1] - start[1], positions[:, 0] - start[0])
    body, turns, direction = body_heading(theta, heading)
    return Candidates(np.vstack([cand.positions, positions]),
                      np.concatenate([cand.headings, theta]),
                      np.concatenate([cand.body_headings, body]),
                      np.concatenate([cand.turns, turns]),
                      np.concatenate([cand.directions, direction]), cand.step_m,
                      cand.nearest_m)


def turns_in_first(current: Footprint, new: Footprint) -> bool:
    """Order of a reconfiguration and an in-place turn: the turn is made in the more compact
    shape (smaller bounding radius), so True means "turn in the current shape, then
    reconfigure at the new heading", False "reconfigure, then turn in the new shape"."""
    return current.bounding_radius_m <= new.bounding_radius_m


# motion_admissible is longer than 80 lines on purpose: one vectorised pass over every
# candidate (the turn in place, the reconfiguration sweep, the drive), the decision's hot
# path, whose intermediate arrays would otherwise travel through a dozen helper arguments.
def motion_admissible(points: np.ndarray | PointView, position: np.ndarray, heading: float,
                      end_positions: np.ndarray, end_headings: np.ndarray, turns: np.ndarray,
                      footprint: Footprint, params: PlannerParams,
                      reconfigure_from: Footprint | None = None,
                      sweep: Footprint | None = None, clearance: np.ndarray | None = None,
                      frames: Placement | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Clearance D_k at each end pose and whether the whole motion there is admissible.

    A motion is: turn in place by ``turns`` to ``end_headings`` (body headings), then drive
    straight (forwards or backwards along the body axis) to the end position, in
    ``footprint``. With ``reconfigure_from`` (the current shape, when it differs) the
    reconfiguration is made in place at q_{i-1}, before or after the turn as
    :func:`turns_in_first` says. Admissible when D_k > d_s at the end (eq. 4;
    ``clearance_metric`` picks the distance), the straight drive keeps a clearance >
    ``sweep_tolerance_m``, the in-place turn keeps more than ``turn_clearance_m`` and the
    reconfiguration's envelope ``sweep`` (``catalogue.sweep(old, new)``), placed where the
    change is made, keeps >= d_s (without ``sweep``: the new footprint there keeps >
    ``sweep_tolerance_m``).

    ``points``: (N, 2) m or a :class:`~planner.geometry.PointView` from ``position``.
    ``clearance`` (K,) m: D_k at the end poses when the caller has it already (it is then
    not computed again). ``frames``: the view's points in the end poses' frames, when the
    caller shares them (a :class:`~planner.geometry.Placement` of these poses).

    Returns:
        (D_k (K,) m, admissible (K,) bool).
    """
    position = np.asarray(position, dtype=float)
    end_positions = np.asarray(end_positions, dtype=float)
    if end_positions.ndim == 1:
        end_positions = end_positions[None, :]
    end_headings = np.asarray(end_headings, dtype=float).reshape(-1)
    turns = np.asarray(turns, dtype=float).reshape(-1)
    view = PointView.of(points, position)
    delta = end_positions - position[None, :]
    travel = np.sqrt(np.square(delta[:, 0]) + np.square(delta[:, 1]))
    lam = float(travel.max())
    radius = footprint.bounding_radius_m
    # exact pruning (points are sorted by distance to q_{i-1}): the drive and the turn stay
    # within lambda + R of q_{i-1}, so points farther than that plus the clearances they
    # need cannot fail them
    n_move = view.within(lam + max(radius, (
        reconfigure_from.bounding_radius_m if reconfigure_from is not None else 0.0),
        sweep.bounding_radius_m if sweep is not None else 0.0)
        + params.safe_distance_m + params.turn_clearance_m + params.sweep_tolerance_m + 1e-6)
    # the straight drive sweeps the footprint lengthened back to q_{i-1} (forwards when the
    # robot reverses); its table comes from the same frames as D_k's
    forwards = delta[:, 0] * np.cos(end_headings) + delta[:, 1] * np.sin(end_headings)
    back = np.where(forwards >= 0, travel, -travel)
    swept = None
    if clearance is None:
        if len(view) == 0:
            clearance = np.full(len(end_positions), np.inf)
        elif params.clearance_metric == "euclidean":
            # with the reference point inside R_X, D_k <= |p_near - x_k| <= nearest +
            # lambda_k, so a point farther than nearest + 2 lambda + R from q_{i-1} cannot
            # be the nearest to any candidate
            hx, hy = footprint.half_extent_m
            ox, oy = footprint.offset_m
            n_clear = len(view)
            if abs(ox) <= hx and abs(oy) <= hy:
                n_clear = view.within(float(view.dist[0]) + 2.0 * lam + radius + 1e-6)
            if frames is None:
                frames = Placement(view, end_positions, end_headings)
            local = frames.local(max(n_clear, n_move))
            if n_move * 3 >= 2 * n_clear:
                # one table for the footprint at the end poses and the swept one: rows
                # (not lengthened, lengthened by ``back``)
                both = min_box_distance(*box_excess(local, footprint,
                                                    np.stack([np.zeros_like(back), back])))
                clearance, swept = both[0], both[1]  # d_Xk(1) (eq. 4), the drive's
            else:
                clearance = min_box_distance(*box_excess(local, footprint))  # eq. (4)
        else:
            clearance = footprint_clearance(view.points, end_positions, end_headings,
                                            footprint, params.clearance_metric)
    else:
        clearance = np.asarray(clearance, dtype=float)
    ok = clearance > params.safe_distance_m  # eq. (4): abolished when d_Xk(1) <= d_s
    if n_move == 0 or not np.count_nonzero(ok):
        return clearance, ok
    tol = params.sweep_tolerance_m
    turn_fp = footprint
    if reconfigure_from is not None:
        # the reconfiguration envelope first: placed at the current heading it is one pose
        # for all candidates, and when it has no room nothing else needs computing
        idx = ok.nonzero()[0]
        if turns_in_first(reconfigure_from, footprint):
            turn_fp = reconfigure_from
            placed_headings = end_headings[idx]
        else:
            placed_headings = np.array([heading])
        envelope = sweep if sweep is not None else footprint
        here = min_box_distance(*box_excess(placed(view.z[:n_move], position, placed_headings),
                                            envelope))
        ok[idx] = here >= params.safe_distance_m if sweep is not None else here > tol
    if swept is not None:
        ok &= swept > tol
    else:
        idx = ok.nonzero()[0]
        if len(idx):
            if frames is None:
                frames = Placement(view, end_positions, end_headings)
            local = frames.local(n_move)
            if len(idx) < len(ok):
                local, back = local[idx], back[idx]
            ok[idx] = min_box_distance(*box_excess(local, footprint, back)) > tol
    idx = ok.nonzero()[0]
    if len(idx):
        ok[idx] = turn_is_clear(view, position, heading, turns[idx], turn_fp, tol,
                                params.turn_clearance_m)
    return clearance, ok


def goal_cost(clearance: np.ndarray, positions: np.ndarray, target: np.ndarray,
              params: PlannerParams, turns: np.ndarray | None = None) -> np.ndarray:
    """f_k = K / (1 + D_k^2) + d_goal(k) (eqs. 5-6), (K,) m; D_k = inf gives the bare
    goal distance. With ``turns`` (rad), ``turn_weight_m_per_rad`` |turn| is added, so of
    candidates with close costs the one needing less turning wins."""
    d_goal = np.hypot(positions[:, 0] - target[0], positions[:, 1] - target[1])  # eq. (6)
    with np.errstate(over="ignore"):
        obstacle = params.distance_factor_m / (1.0 + np.square(clearance))
    cost = obstacle + d_goal  # eq. (5)
    if turns is not None and params.turn_weight_m_per_rad:
        cost = cost + params.turn_weight_m_per_rad * np.abs(turns)
    return cost


def perturb(points: np.ndarray, position: np.ndarray, heading: float, chosen: np.ndarray,
            footprint: Footprint, params: PlannerParams, rng: np.random.Generator,
            reconfigure_from: Footprint | None = None,
            sweep: Footprint | None = None) -> tuple[np.ndarray, float, float]:
    """Eq. (7): q_i = f(x_i(k)) + (rand - 1/2), here scaled by ``perturbation_m`` per axis.

    The offset per axis is at most a quarter of the step (so it cannot reverse a short step)
    and is halved up to ``perturbation_retries`` times while the perturbed motion is
    not admissible (it must keep D > d_s); if none is, the unperturbed point is kept.

    Returns:
        (q_i (2,) m, body heading rad, clearance m) of the kept point.
    """
    step = float(np.hypot(chosen[0] - position[0], chosen[1] - position[1]))
    scale = min(params.perturbation_m, 0.5 * step)  # never more than a quarter step per axis
    offset = scale * (rng.random(2) - 0.5)  # eq. (7)
    if params.perturbation_m == 0:
        base_heading, _, _ = body_heading(
            math.atan2(chosen[1] - position[1], chosen[0] - position[0]), heading)
        d0 = footprint_clearance(points, chosen, np.array([base_heading]), footprint,
                                 params.clearance_metric)[0]
        return chosen, base_heading, float(d0)
    scales = 0.5 ** np.arange(params.perturbation_retries + 1)
    tries = np.empty((len(scales) + 1, 2))  # the offset halved k times, then the bare point
    tries[:-1] = chosen[None, :] + scales[:, None] * offset[None, :]
    tries[-1] = chosen
    motion = np.arctan2(tries[:, 1] - position[1], tries[:, 0] - position[0])
    # the full offset first (it usually passes), then the halvings and the bare point
    head, turn, _ = body_heading(float(motion[0]), heading)
    clearance, ok = motion_admissible(points, position, heading, tries[:1], np.array([head]),
                                      np.array([turn]), footprint, params, reconfigure_from,
                                      sweep)
    if ok[0]:
        return tries[0], head, float(clearance[0])
    heads, turns, _ = body_heading(motion[1:], heading)
    clearance, ok = motion_admissible(points, position, heading, tries[1:], heads, turns,
                                      footprint, params, reconfigure_from, sweep)
    good = np.flatnonzero(ok)
    pick = int(good[0]) if len(good) else len(ok) - 1
    return tries[1 + pick], float(heads[pick]), float(clearance[pick])
