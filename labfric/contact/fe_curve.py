"""mu(v) of the time-domain FE method over several speeds with a two-rung error estimate: each
speed at the requested resolution and at a coarser one, by the small-strain solver
(``labfric.contact.fe``) or, given a Yeoh energy, the finite-strain one (``labfric.contact.fe_finite``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

from labfric.contact.fe import solve_fe_sliding
from labfric.contact.fe_common import FEResolution, FESliding
from labfric.contact.fe_finite import solve_fe_finite_sliding

__all__ = ["FECurve", "solve_fe_curve", "solve_fe_ladder", "ladder_resolution", "solve_fe_steady_ladder", "STEADY_RUNGS", "steady_estimate"]


@dataclass
class FECurve:
    speeds_m_s: list[float]
    states: list[FESliding]          # at the finer resolution
    coarse: list[FESliding]          # at half the resolution (for the error estimate)
    resolution: FEResolution
    error_estimate: list[float]      # |mu_h - mu_2h| / |mu_h| per speed
    wall_time_s: float
    ladder: list[dict] | None = None  # the rungs solved by ``solve_fe_ladder``

    @property
    def mu(self) -> list[float]:
        return [s.mu for s in self.states]


def _one(args) -> FESliding:
    profile, block, pressure, speed, resolution, length, max_periods, steady_tol, yeoh = args
    if yeoh is not None:
        return solve_fe_finite_sliding(profile, block, pressure, speed, resolution, length, yeoh=yeoh,
                                       max_periods=max_periods, steady_tol=steady_tol)
    return solve_fe_sliding(profile, block, pressure, speed, resolution, length,
                            max_periods=max_periods, steady_tol=steady_tol)


def solve_fe_curve(profile, block, pressure_Pa: float, speeds: Sequence[float],
                   resolution: FEResolution = FEResolution(), block_length_m: float | None = None,
                   workers: int = 1, max_periods: int = 20, steady_tol: float = 1e-3,
                   yeoh=None, coarse_resolution: FEResolution | None = None) -> FECurve:
    """mu(v) at ``resolution`` and at half of it (half the elements per period and half the
    steps; or at ``coarse_resolution``), the error estimate being their relative difference (for a
    second-order scheme about three times the error of the finer rung: conservative). ``yeoh``
    (a ``contact.fe_finite.Yeoh``): the finite-strain solver instead of the small-strain one."""
    t0 = time.perf_counter()
    speeds = [float(v) for v in speeds]
    coarse_res = coarse_resolution or FEResolution(max(4, resolution.elements_per_period // 2),
                                                   max(8, resolution.steps_per_period // 2),
                                                   1.0 + 2.0 * (resolution.growth - 1.0))
    jobs = [(profile, block, pressure_Pa, v, r, block_length_m, max_periods, steady_tol, yeoh)
            for r in (resolution, coarse_res) for v in speeds]
    if workers and workers > 1 and len(jobs) > 1:
        from labfric.processes import worker_pool

        with worker_pool(min(workers, len(jobs))) as pool:
            results = list(pool.map(_one, jobs))
    else:
        results = [_one(j) for j in jobs]
    fine, coarse = results[:len(speeds)], results[len(speeds):]
    estimate = [abs(a.mu - b.mu) / max(abs(a.mu), 1e-300) for a, b in zip(fine, coarse)]
    return FECurve(speeds, fine, coarse, resolution, estimate, time.perf_counter() - t0)


def ladder_resolution(elements: int) -> FEResolution:
    """Rung of the FE resolution ladder: ``elements`` P2 elements per period, 4 time steps per
    element width, and an element height growth with depth whose excess over 1 halves as the
    elements double (1.25 at 64 elements, the fixed default; 2 at 16), so that every rung refines
    the mesh in x, in depth and in time together."""
    return FEResolution(int(elements), 4 * int(elements), 1.0 + 16.0 / int(elements))


def _solve_rung(profile, block, pressure_Pa, speeds, resolution, block_length_m, max_periods, steady_tol, pool):
    jobs = [(profile, block, pressure_Pa, v, resolution, block_length_m, max_periods, steady_tol, None)
            for v in speeds]
    if pool is not None and len(jobs) > 1:
        return list(pool.map(_one, jobs))
    return [_one(j) for j in jobs]


def solve_fe_ladder(profile, block, pressure_Pa: float, speeds: Sequence[float], tolerance: float,
                    start_elements: int = 8, max_elements: int = 128, block_length_m: float | None = None,
                    workers: int = 1, max_periods: int = 20, steady_tol: float = 1e-3, progress=None) -> FECurve:
    """mu(v) of the small-strain FE method at the first rung of the ladder ``start_elements``,
    2x, 4x, ... (``ladder_resolution``) whose estimate |mu_h - mu_2h| / |mu_h| (against the rung
    before) is within ``tolerance`` at every speed, or at ``max_elements`` (then the estimate
    exceeds the tolerance and says so). Each rung's coarse partner is the rung before: nothing is
    solved twice."""
    t0 = time.perf_counter()
    speeds = [float(v) for v in speeds]
    pool = None
    if workers and workers > 1 and len(speeds) > 1:
        from labfric.processes import worker_pool

        pool = worker_pool(min(workers, len(speeds)))
    ladder: list[dict] = []
    try:
        elements = int(start_elements)
        previous = None
        while True:
            t = time.perf_counter()
            if progress is not None:
                last = ladder[-1]["max_error_estimate"] if ladder else None
                progress(f"FE rung {len(ladder) + 1}: {elements} elements per period, {len(speeds)} speed(s)"
                         + ("" if last is None else f" (estimate so far {last:.2g})"))
            resolution = ladder_resolution(elements)
            states = _solve_rung(profile, block, pressure_Pa, speeds, resolution, block_length_m, max_periods,
                                 steady_tol, pool)
            estimate = None if previous is None else [abs(a.mu - b.mu) / max(abs(a.mu), 1e-300)
                                                      for a, b in zip(states, previous)]
            ladder.append({"elements_per_period": elements, "wall_time_s": time.perf_counter() - t,
                           "max_error_estimate": None if estimate is None else max(estimate)})
            if estimate is not None and (max(estimate) <= tolerance or 2 * elements > max_elements):
                break
            previous, elements = states, 2 * elements
    finally:
        if pool is not None:
            pool.shutdown()
    return FECurve(speeds, states, previous, resolution, estimate, time.perf_counter() - t0, ladder)


#: the rungs of the steady FE ladder: elements across the narrowest contact of the estimate
STEADY_RUNGS = (8, 16, 32)


#: the largest ratio of consecutive rung differences ``steady_estimate`` trusts: 2^3, third order
#: at doubled elements (Q2 displacements converge at second order, the contact edges slower)
MAX_RUNG_RATIO = 8.0


def steady_estimate(mus: Sequence[float], mu_energy: float) -> float:
    """The relative error estimate of the last of ``mus`` (mu from the force at the rungs so far,
    each with twice the elements of the one before) on a rung whose mu from the dissipation is
    ``mu_energy``: the larger of

    * the distance to the rungs' limit: with three rungs whose differences d1, d2 shrink (same sign,
      ratio r = d1 / d2 > 1, at most ``MAX_RUNG_RATIO``) the remaining geometric tail
      |d2| / (r - 1) (Richardson's extrapolation with the measured order log2 r), else |d2| itself;
    * the gap between mu from the force (the pressure on the slopes) and from the dissipation in the
      arms: both converge to the same limit, so their gap bounds neither but flags a rung where one
      of them is far off.

    Why not the raw rung difference: on Hunter's cylinder at 1 mm/s (fitted meshes) mu converges
    at order 1.4 (-3.8, -1.2, -0.24 % at 8, 16, 32 elements across the contact), so the last
    difference (1.0 %) is four times the error while the tail (0.57 %) is twice it."""
    scale = max(abs(mus[-1]), 1e-300)
    gap = abs(mus[-1] - mu_energy) / scale
    d2 = mus[-1] - mus[-2]
    tail = abs(d2)
    if len(mus) >= 3:
        d1 = mus[-2] - mus[-3]
        if d1 * d2 > 0.0 and abs(d1) > abs(d2):
            tail = abs(d2) / (min(abs(d1 / d2), MAX_RUNG_RATIO) - 1.0)
    return max(tail / scale, gap)


def _steady_speed(args) -> tuple[list, list[dict]]:
    """One speed's steady FE ladder: the rungs of ``STEADY_RUNGS`` up to the first whose
    estimate (``steady_estimate``: the rungs' remaining tail, the gap between mu from the force
    and from the dissipation) is within the tolerance; the
    contact estimate (spectral) once for all rungs. Returns (states per rung, the rungs' records)."""
    from labfric.contact.fe_steady import SteadyResolution, contact_intervals, solve_fe_steady

    profile, block, pressure, speed, tolerance, rungs = args
    intervals, narrowest, loaded, _ = contact_intervals(profile, block, pressure, speed)
    states, records = [], []
    for n in rungs:
        state = solve_fe_steady(profile, block, pressure, speed, SteadyResolution.rung(n),
                                estimate=(intervals, narrowest, loaded))
        estimate = None if not states else steady_estimate([s.mu for s in states] + [state.mu], state.mu_energy)
        states.append(state)
        records.append({"elements_per_contact": n, "wall_time_s": state.wall_time_s, "error_estimate": estimate,
                        "contact_width_estimate_m": narrowest, **state.mesh_summary})
        if estimate is not None and estimate <= tolerance:
            break
    return states, records


def solve_fe_steady_ladder(profile, block, pressure_Pa: float, speeds: Sequence[float], tolerance: float,
                           rungs: Sequence[int] | None = None, workers: int = 1, progress=None) -> FECurve:
    """mu(v) of the steady FE method (``labfric.contact.fe_steady``): each speed climbs its own
    ladder of meshes graded towards its contact (``_steady_speed``), so a speed refines only
    while its own estimate exceeds the tolerance. ``ladder``: per speed the rungs solved."""
    t0 = time.perf_counter()
    speeds = [float(v) for v in speeds]
    rungs = tuple(STEADY_RUNGS if rungs is None else rungs)
    jobs = [(profile, block, pressure_Pa, v, tolerance, rungs) for v in speeds]
    if progress is not None:
        progress(f"steady FE: {len(speeds)} speed(s), meshes graded towards the contact, "
                 f"{', '.join(str(n) for n in rungs)} elements across it")
    if workers and workers > 1 and len(jobs) > 1:
        from labfric.processes import worker_pool

        # the fastest speeds have the narrowest contacts and the finest meshes: first in the pool
        order = sorted(range(len(jobs)), key=lambda i: -speeds[i])
        with worker_pool(min(workers, len(jobs))) as pool:
            done = list(pool.map(_steady_speed, [jobs[i] for i in order]))
        results = [None] * len(jobs)
        for i, r in zip(order, done):
            results[i] = r
    else:
        results = [_steady_speed(j) for j in jobs]
    fine = [r[0][-1] for r in results]
    coarse = [r[0][-2] if len(r[0]) > 1 else r[0][-1] for r in results]
    estimate = [r[1][-1]["error_estimate"] if r[1][-1]["error_estimate"] is not None else math.inf
                for r in results]
    ladder = [{"speed_m_s": v, "rungs": r[1]} for v, r in zip(speeds, results)]
    return FECurve(speeds, fine, coarse, fine[0].resolution, estimate, time.perf_counter() - t0, ladder)
