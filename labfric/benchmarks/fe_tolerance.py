"""The FE resolution ladder against the tolerance asked (suite ``fe``): wall time, the rung where
the ladder stopped, its own error estimate and the true error, on the full-contact sinusoid of
``fe_time`` (standard linear solid, 5 speeds through the loss peak, a layer kH = 1) whose closed
form is known (Carbone & Mangialardi 2008). The ladder starts at 8 P2 elements per period and
doubles until the estimate |mu_h - mu_2h| / |mu_h| is within the tolerance at every speed.
"""

from __future__ import annotations

import time

from labfric.bench import Table


def run(quick: bool = False) -> list[Table]:
    from labfric.benchmarks.fe_time import P0, _full_contact_case
    from labfric.contact.fe_curve import solve_fe_ladder

    profile, block, speeds, expected = _full_contact_case()
    table = Table("hysteresis FE: time against the tolerance asked (ladder from 8 elements per period; full "
                  "contact, SLS, 5 speeds)",
                  ["tolerance", "time_s", "elements_per_period", "rungs", "max_error_estimate", "mu_max_rel_error"])
    for tolerance in ((0.05, 0.01) if quick else (0.05, 0.01, 0.001)):
        t0 = time.perf_counter()
        curve = solve_fe_ladder(profile, block, P0, speeds, tolerance, steady_tol=min(1e-3, 0.1 * tolerance))
        elapsed = time.perf_counter() - t0
        error = max(abs(s.mu / e - 1) for s, e in zip(curve.states, expected))
        table.add(tolerance, elapsed, curve.resolution.elements_per_period, len(curve.ladder),
                  max(curve.error_estimate), error)
    table.notes.append("issue 14: a fixed 64 elements per period took 264 s at tolerance 0.01 for 0.01 % error")
    return [table]
