"""Benchmark of the steady FE on meshes graded towards the contact (``labfric.contact.fe_steady``,
suite ``fe``), the method=fe default on a periodic small-strain block (issue 21).

1. Hunter's (1961) cylinder: R = 2 mm, 20 N/m, a standard linear solid (G_inf = 1 MPa,
   G_1 = 2 MPa, tau = 1 ms; incompressible), posed as a 20 mm periodic array on a 10 mm block
   (the spectral method agrees with the isolated cylinder to 0.12 % here), at 1, 10 and 100 mm/s
   (v tau / a0 = 0.009, 0.09, 0.9): ``solve_hysteresis`` with method=fe, tolerance 0.01 (the
   ladder 8, 16, 32 elements across the contact), mu against Hunter's semi-analytical solution
   (``labfric.contact.analytic.hunter_solution``), wall and CPU time. Target (issue 21): within
   1 % in under 15 s per speed (a quiet 2-core machine; main: 47 % off, or mu = 9e-17, in 45 s).
2. The contact-width sweep: the same material and load on cylinders whose relaxed contact is 1/4
   to 1/100 of the period (radius scaled, load fixed), at the loss peak, against the spectral
   method converged on the same periodic problem (65536 points). Targets: within 1 %, under 15 s.
3. A deep block standing in for Hunter's half-space: the same cylinder at the loss peak on blocks
   10 and 40 mm deep (period twice the depth), against Hunter and against the spectral method on
   the same block (which separates the depth's error from the FE's). Target: the 40 mm block
   within 1 % of Hunter.

The CONTACT rolling cylinder (Vollebregt's viscoelastic cylinders, ``examples/visc_cylindr`` of the
public CONTACT repository, after Wang & Knothe 1993) is ``fe_contact_cylinder``: CONTACT's listed
results cited there, the pair posed as Hunter's problem, the spectral method and the FE on a 0.4 m
block.
"""

from __future__ import annotations

import math
import time

from labfric.bench import Table

G_INF, G_1, TAU = 1.0e6, 2.0e6, 1.0e-3
RADIUS, LOAD, PERIOD, HEIGHT = 2e-3, 20.0, 20e-3, 10e-3


def _sls():
    from labfric.models.viscoelastic import PronySeries

    return PronySeries.from_arrays(G_INF + G_1, [G_1 / (G_INF + G_1)], [TAU], G_INF / (G_INF + G_1))


def _solve(profile, speed: float, tolerance: float = 0.01):
    return _solve_at(profile, speed, HEIGHT, PERIOD, tolerance)


def hunter_table(quick: bool = False) -> Table:
    from labfric.contact.analytic import StandardLinearSolid, hunter_solution
    from labfric.contact.substrates import SineProfile

    profile = SineProfile(PERIOD, 6e-3, tip_radius=RADIUS)
    reference = StandardLinearSolid.from_shear(G_INF, G_1, TAU)
    table = Table("hysteresis FE (steady, graded mesh): Hunter's cylinder, R = 2 mm, 20 N/m, SLS tau = 1 ms, "
                  "20 mm period, 10 mm block, tolerance 0.01",
                  ["speed_m_s", "mu_hunter", "mu_fe", "rel_error", "error_estimate", "elements_per_contact",
                   "elements", "wall_s", "cpu_s"])
    for v in ((0.1,) if quick else (1e-3, 1e-2, 1e-1)):
        truth = hunter_solution(reference, RADIUS, LOAD, v).mu
        data, wall, cpu = _solve(profile, v)
        if "refused" in data:
            table.add(v, truth, "refused", float("nan"), float("nan"), 32, 0, wall, cpu)
            table.notes.append(f"{v:g} m/s: {data['refused']}")
            continue
        rung = data["resolution_ladder"][0]["rungs"][-1]
        table.add(v, truth, data["mu_hys"][0], abs(data["mu_hys"][0] / truth - 1.0), data["error_estimate"],
                  rung["elements_per_contact"], rung["elements"], wall, cpu)
    table.notes.append("main (time-domain FE, 64 elements per period): 47 % off at 1 mm/s, mu = 8.9e-17 at 10 and "
                       "100 mm/s, 45 s; felupe 3-7 % in 24-42 s (issue 21); the first steady FE (graded about the "
                       "tip, linear arm update): 1 mm/s refused (estimate 1.6 % at 32 elements, 18.8 s)")
    table.notes.append("cpu_s: process CPU time (the machine may be shared: the wall time then overstates)")
    table.target("within 1 % of Hunter in under 15 s per speed",
                 all(r[3] < 0.01 and r[7] < 15 for r in table.rows),
                 ", ".join(f"{r[0]:g} m/s: " + ("refused" if r[2] == "refused" else f"{r[3]:.2%}")
                           + f" in {r[7]:.1f} s ({r[8]:.1f} s CPU)" for r in table.rows))
    return table


def width_table(quick: bool = False) -> Table:
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import SineProfile

    block = ViscoelasticBlock(_sls(), 0.5, HEIGHT)
    E_relaxed = 4.0 * G_INF
    table = Table("hysteresis FE (steady, graded mesh): contact width sweep at the loss peak, against the spectral "
                  "method on the same periodic problem", ["contact_over_period", "tip_radius_m", "mu_spectral",
                                                          "mu_fe", "rel_error", "error_estimate", "wall_s", "cpu_s"])
    for ratio in ((1 / 10, 1 / 100) if quick else (1 / 4, 1 / 10, 1 / 30, 1 / 100)):
        a0 = 0.5 * ratio * PERIOD                                   # relaxed Hertz half-width
        radius = a0 * a0 * math.pi * E_relaxed / (4.0 * LOAD)
        natural = PERIOD ** 2 / (4 * math.pi ** 2 * radius)     # the plain sine's crest radius is R here
        profile = SineProfile(PERIOD, max(min(6e-3, 2.0 * natural), 1.2 * natural), tip_radius=radius)
        v = a0 / TAU
        reference = solve_steady_contact(profile, block, LOAD / PERIOD, v, 65536, tol=1e-9).mu
        data, wall, cpu = _solve(profile, v)
        if "refused" in data:
            table.add(ratio, radius, reference, "refused", float("nan"), float("nan"), wall, cpu)
            table.notes.append(f"1/{1 / ratio:.0f}: {data['refused']}")
            continue
        table.add(ratio, radius, reference, data["mu_hys"][0], abs(data["mu_hys"][0] / reference - 1.0),
                  data["error_estimate"], wall, cpu)
    table.notes.append("contact_over_period: 2 a0 / L with a0 the relaxed Hertz half-width; v = a0 / tau")
    table.target("within 1 % of the spectral method at every width", all(r[4] < 0.01 for r in table.rows),
                 ", ".join(f"1/{1 / r[0]:.0f}: " + ("refused" if r[3] == "refused" else f"{r[4]:.2%}")
                           for r in table.rows))
    table.target("under 15 s per width", all(r[6] < 15 for r in table.rows),
                 ", ".join(f"1/{1 / r[0]:.0f}: {r[6]:.1f} s ({r[7]:.1f} s CPU)" for r in table.rows))
    return table


def halfspace_table(quick: bool = False) -> Table:
    """Hunter's cylinder on the half-space it was solved for: the periodic block deepened (period
    twice the depth) until the isolated contact is a 1/140 .. 1/560 of the period, at the loss peak.
    The FE against Hunter (the half-space) and against the spectral method on the same periodic
    block (65,536 points): the first difference is the depth's error plus the FE's, the second the
    FE's alone."""
    from labfric.contact.analytic import StandardLinearSolid, hunter_solution
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import SineProfile

    v = 0.1
    truth = hunter_solution(StandardLinearSolid.from_shear(G_INF, G_1, TAU), RADIUS, LOAD, v).mu
    table = Table("hysteresis FE (steady): a deep block standing in for Hunter's half-space, R = 2 mm, 20 N/m, "
                  "SLS tau = 1 ms, v = 0.1 m/s (the loss peak), period = 2 x depth, tolerance 0.01",
                  ["depth_m", "period_m", "mu_hunter", "mu_spectral", "mu_fe", "fe_vs_hunter", "fe_vs_spectral",
                   "spectral_vs_hunter", "error_estimate", "wall_s", "cpu_s"])
    for depth in ((40e-3,) if quick else (10e-3, 40e-3)):
        period = 2.0 * depth
        natural = period ** 2 / (4 * math.pi ** 2 * RADIUS)
        profile = SineProfile(period, max(6e-3, 1.2 * natural), tip_radius=RADIUS)
        block = ViscoelasticBlock(_sls(), 0.5, depth)
        spectral = solve_steady_contact(profile, block, LOAD / period, v, 65536, tol=1e-9).mu
        data, wall, cpu = _solve_at(profile, v, depth, period)
        if "refused" in data:
            table.add(depth, period, truth, spectral, "refused", *(float("nan"),) * 3, float("nan"), wall, cpu)
            table.notes.append(f"depth {depth:g} m: {data['refused']}")
            continue
        mu = data["mu_hys"][0]
        table.add(depth, period, truth, spectral, mu, abs(mu / truth - 1.0), abs(mu / spectral - 1.0),
                  abs(spectral / truth - 1.0), data["error_estimate"], wall, cpu)
    table.notes.append("Vollebregt's CONTACT viscoelastic cylinders (examples/visc_cylindr, after Wang & Knothe 1993): "
                       "the table of fe_contact_cylinder (its deep block 0.4 m, against CONTACT's listing and Hunter)")
    table.target("the deepest block within 1 % of Hunter's half-space", bool(table.rows) and all(
        isinstance(r[4], float) and r[5] < 0.01 for r in table.rows[-1:]),
                 ", ".join(f"depth {r[0] * 1e3:g} mm: " + ("refused" if r[4] == "refused" else f"{r[5]:.2%}")
                           for r in table.rows))
    return table


def _solve_at(profile, speed: float, depth: float, period: float, tolerance: float = 0.01):
    """``_solve`` at the load LOAD on another period and depth."""
    from labfric.contact import solve_hysteresis
    from labfric.contact.hysteresis import HysteresisProblem
    from labfric.errors import InputError

    sls = _sls()
    problem = HysteresisProblem(material=sls, series=sls, terms=[profile], pressure_Pa=LOAD / period,
                                speeds_m_s=[speed], method="fe", method_reason="benchmark", block_height_m=depth,
                                tolerance=tolerance)
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        data = solve_hysteresis(problem).data
    except InputError as refusal:
        data = {"refused": str(refusal)}
    return data, time.perf_counter() - wall, time.process_time() - cpu


def run(quick: bool = False) -> list[Table]:
    # quick: Hunter at the loss peak only (about 5 s); the sweep and the slow speeds in the full run
    return [hunter_table(quick)] + ([] if quick else [width_table(quick), halfspace_table(quick)])
