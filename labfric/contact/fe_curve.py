"""mu(v) of the time-domain FE method over several speeds with a two-rung error estimate: each
speed at the requested resolution and at a coarser one, by the small-strain solver
(``labfric.contact.fe``) or, given a Yeoh energy, the finite-strain one (``labfric.contact.fe_finite``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Sequence

from labfric.contact.fe import solve_fe_sliding
from labfric.contact.fe_common import FEResolution, FESliding
from labfric.contact.fe_finite import solve_fe_finite_sliding

__all__ = ["FECurve", "solve_fe_curve"]


@dataclass
class FECurve:
    speeds_m_s: list[float]
    states: list[FESliding]          # at the finer resolution
    coarse: list[FESliding]          # at half the resolution (for the error estimate)
    resolution: FEResolution
    error_estimate: list[float]      # |mu_h - mu_2h| / |mu_h| per speed
    wall_time_s: float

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
