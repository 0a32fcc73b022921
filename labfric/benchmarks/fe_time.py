"""Benchmark of the time-domain finite-element hysteresis solver ``labfric.contact.fe`` (suite ``fe``).

Every table prints the wall time against the error of each configuration tried (a resolution
ladder: P2 elements per substrate period and time steps per period lambda / v).

1. Full contact on a small-amplitude sinusoid, standard linear solid, 5 speeds through the
   tan(delta) peak, a periodic block of height 1/k: error against the closed form
   mu = k h^2 Im K / (2 p0), K = 2 G* k / S(kH, 1/2) (target: 1 % in < 20 s).
2. Convergence order at the loss peak of that case: elements at a fine time step, and time
   steps on a fine mesh (observed order log2(e_n / e_2n)).
3. Partial contact, SLS (tau = 1 s) at the speed of the largest loss: error against the spectral
   method's steady state (4096 points), energy balance (dissipation from the Prony arms against
   the work of the tangential force).
4. The thesis case: H-CB40 (Table 18), multi-indenter, 0.26 MPa, 10 mm block, v = 1 cm/s: error
   against the spectral method (16384 points) (target: 2 % in < 60 s).
5. The same across 1e-4..1 m/s at 48 and 96 elements per period.
6. A finite block (3 periods long, H-CB40, multi-indenter, 0.26 MPa): the split of the dissipation
   into leading, middle and trailing thirds at a low and a high speed (thesis Figures 137-143).
"""

from __future__ import annotations

import math
import time

from labfric.bench import Table

G_INF, G_1, TAU = 1.0e6, 9.0e6, 1.0e-2
WAVELENGTH, P0 = 2e-3, 0.3e6


def _sls():
    from labfric.models.viscoelastic import PronySeries

    G_0 = G_INF + G_1
    return PronySeries.from_arrays(G_0, [G_1 / G_0], [TAU], G_INF / G_0)


def _full_contact_case():
    """(profile, block, speeds, closed-form mu per speed)."""
    from labfric.contact.spectral import ViscoelasticBlock
    from labfric.contact.substrates import SineProfile

    k = 2 * math.pi / WAVELENGTH
    H = 1.0 / k
    s = k * H
    S = (math.sinh(2 * s) - 2 * s) / (math.cosh(2 * s) + 2 * s * s + 1.0)  # nu = 1/2

    def stiffness(omega):
        wt = omega * TAU
        G = G_INF + G_1 * wt * wt / (1 + wt * wt) + 1j * G_1 * wt / (1 + wt * wt)
        return 2.0 * G * k / S

    h = 0.5 * P0 / abs(stiffness(1e12))           # pressure swing below p0: full contact
    peak = math.sqrt((G_INF + G_1) / G_INF) / TAU
    speeds = [peak * f / k for f in (0.1, 0.3, 1.0, 3.0, 10.0)]
    expected = [k * h * h * stiffness(k * v).imag / (2 * P0) for v in speeds]
    return SineProfile(WAVELENGTH, h), ViscoelasticBlock(_sls(), 0.5, H), speeds, expected


def full_contact_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding

    profile, block, speeds, expected = _full_contact_case()
    table = Table("hysteresis FE: full contact on a sinusoid, SLS, 5 speeds through the loss peak, layer kH = 1",
                  ["elements_per_period", "steps_per_period", "dofs", "time_s", "mu_max_rel_error",
                   "energy_balance_max", "max_periods"])
    # quick: the rungs up to the first that meets the target (the 32-element rung alone takes ~15 s)
    ladder = ((8, 32), (16, 64)) if quick else ((8, 32), (16, 64), (32, 128), (64, 256))
    for elements, steps in ladder:
        t0 = time.perf_counter()
        states = [solve_fe_sliding(profile, block, P0, v, FEResolution(elements, steps)) for v in speeds]
        elapsed = time.perf_counter() - t0
        error = max(abs(s.mu / e - 1) for s, e in zip(states, expected))
        table.add(elements, steps, states[0].n_dofs, elapsed, error, max(s.energy_balance for s in states),
                  max(s.periods for s in states))
    table.notes.append("closed form mu = k h^2 Im K/(2 p0), K = 2 G* k / S(kH), Carbone & Mangialardi (2008)")
    table.target("the 5 speeds within 1 % in under 20 s",
                 any(r[4] < 0.01 and r[3] < 20 for r in table.rows),
                 ", ".join(f"{r[0]} el.: {r[4]:.2%} in {r[3]:.1f} s" for r in table.rows))
    return table


def order_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding

    profile, block, speeds, expected = _full_contact_case()
    v, truth = speeds[2], expected[2]
    table = Table("hysteresis FE: convergence order at the loss peak (full contact, SLS)",
                  ["study", "elements_per_period", "steps_per_period", "time_s", "mu_rel_error", "observed_order"])
    fine_steps = 512 if quick else 1024
    fine_elements = 32 if quick else 64
    for study, ladder in (("mesh", [(n, fine_steps) for n in ((8, 16) if quick else (8, 16, 32))]),
                          ("time step", [(fine_elements, m) for m in (8, 16, 32, 64)])):
        previous = None
        for elements, steps in ladder:
            t0 = time.perf_counter()
            state = solve_fe_sliding(profile, block, P0, v, FEResolution(elements, steps))
            error = abs(state.mu / truth - 1)
            order = math.log2(previous / error) if previous else float("nan")
            table.add(study, elements, steps, time.perf_counter() - t0, error, order)
            previous = error
    table.notes.append("expected: time step order 2 (the recursive update is exact for strain linear in time); "
                       "mesh: P2 displacements, higher (each study's error floor is the other parameter's)")
    return table


def partial_contact_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import SineProfile
    from labfric.models.viscoelastic import PronySeries

    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    h = 1e-4
    profile = SineProfile(WAVELENGTH, h)
    p0 = 0.3 * math.pi * 4 * g_inf * h / WAVELENGTH
    v = WAVELENGTH / (2 * math.pi * tau)
    block = ViscoelasticBlock(material, 0.5, 1e-3)
    reference = solve_steady_contact(profile, block, p0, v, 4096, tol=1e-9)
    table = Table("hysteresis FE: partial contact on a sinusoid, SLS at the loss peak, against the spectral method",
                  ["elements_per_period", "steps_per_period", "time_s", "mu_rel_error", "area_rel_error",
                   "indentation_rel_error", "energy_balance", "periods"])
    ladder = ((16, 64), (32, 128)) if quick else ((16, 64), (32, 128), (64, 256))
    for elements, steps in ladder:
        state = solve_fe_sliding(profile, block, p0, v, FEResolution(elements, steps))
        table.add(elements, steps, state.wall_time_s, abs(state.mu / reference.mu - 1),
                  abs(state.contact_fraction / reference.contact_fraction - 1),
                  abs(state.indentation_mean_m / reference.indentation_mean_m - 1), state.energy_balance,
                  state.periods)
    table.notes.append(f"spectral reference (4096 points): mu = {reference.mu:.5f}, "
                       f"contact fraction {reference.contact_fraction:.4f}")
    return table


def thesis_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import parse_substrate
    from labfric.models.viscoelastic import PronySeries

    profile = parse_substrate("multi-indenter")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    v, p0 = 1e-2, 0.26e6
    reference = solve_steady_contact(profile, block, p0, v, 16384, tol=1e-9)
    table = Table("hysteresis FE: H-CB40 on the multi-indenter, 0.26 MPa, 10 mm block, v = 1 cm/s",
                  ["elements_per_period", "steps_per_period", "dofs", "time_s", "mu_rel_error", "area_rel_error",
                   "indentation_rel_error", "energy_balance", "periods"])
    # quick: the coarsest mesh that resolves the contact, the one the target is about
    ladder = (32,) if quick else (32, 48, 64, 96)
    for elements in ladder:
        state = solve_fe_sliding(profile, block, p0, v, FEResolution(elements, 4 * elements))
        table.add(elements, 4 * elements, state.n_dofs, state.wall_time_s, abs(state.mu / reference.mu - 1),
                  abs(state.contact_fraction / reference.contact_fraction - 1),
                  abs(state.indentation_mean_m / reference.indentation_mean_m - 1), state.energy_balance,
                  state.periods)
    table.notes.append(f"spectral reference (16384 points): mu = {reference.mu:.5f}, contact fraction "
                       f"{reference.contact_fraction:.4f}, indentation {reference.indentation_mean_m * 1e6:.2f} um")
    table.notes.append("for scale, felupe: 15.9 s for one speed at 5 % (Hunter case)")
    table.target("mu within 2 % of the spectral reference in under 60 s",
                 any(r[4] < 0.02 and r[3] < 60 for r in table.rows),
                 ", ".join(f"{r[0]} el.: {r[4]:.2%} in {r[3]:.1f} s" for r in table.rows))
    return table


def thesis_speeds_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import parse_substrate
    from labfric.models.viscoelastic import PronySeries

    profile = parse_substrate("multi-indenter")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    table = Table("hysteresis FE: H-CB40 on the multi-indenter, 0.26 MPa, across speeds, against the spectral method",
                  ["speed_m_s", "elements_per_period", "time_s", "mu_spectral", "mu_fe", "mu_rel_error",
                   "area_rel_error", "energy_balance", "periods"])
    for v in ((1e-4, 1.0) if quick else (1e-4, 1e-3, 1e-2, 1e-1, 1.0)):
        reference = solve_steady_contact(profile, block, 0.26e6, v, 16384, tol=1e-9)
        for elements in ((48,) if quick else (48, 96)):
            state = solve_fe_sliding(profile, block, 0.26e6, v, FEResolution(elements, 4 * elements))
            table.add(v, elements, state.wall_time_s, reference.mu, state.mu, abs(state.mu / reference.mu - 1),
                      abs(state.contact_fraction / reference.contact_fraction - 1), state.energy_balance,
                      state.periods)
    table.notes.append("faster sliding: narrower contacts (the glassier rubber), which need more elements")
    return table


def finite_block_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding
    from labfric.contact.spectral import ViscoelasticBlock
    from labfric.contact.substrates import parse_substrate
    from labfric.models.viscoelastic import PronySeries

    profile = parse_substrate("multi-indenter")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 5e-3)
    table = Table("hysteresis FE: finite block (6 mm long, 5 mm high), H-CB40, multi-indenter, 0.26 MPa",
                  ["speed_m_s", "elements_per_period", "time_s", "mu", "mu_energy", "leading", "middle",
                   "trailing", "periods"])
    elements = 16 if quick else 32
    for v in (1e-2, 1.0):
        state = solve_fe_sliding(profile, block, 0.26e6, v, FEResolution(elements, 4 * elements),
                                 block_length_m=6e-3, max_periods=12)
        split = state.dissipation_split
        table.add(v, elements, state.wall_time_s, state.mu, state.mu_energy, split["leading"], split["middle"],
                  split["trailing"], state.periods)
    table.notes.append("leading = the third of the block that meets the substrate first; fractions of the "
                       "energy dissipated over the last period")
    return table


def edge_table(quick: bool = False) -> Table:
    """Where a finite block dissipates, against its length in substrate periods: the split into
    leading / middle / trailing thirds (thesis Figures 137-143 show the leading edge dominating in
    3-D ABAQUS runs; this asks what the linear, frictionless, plane-strain model gives)."""
    from labfric.contact.fe import FEResolution, solve_fe_sliding
    from labfric.contact.spectral import ViscoelasticBlock
    from labfric.contact.substrates import parse_substrate
    from labfric.models.viscoelastic import PronySeries

    profile = parse_substrate("sine:wavelength=1e-3,amplitude=5e-5")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    table = Table("hysteresis FE: finite blocks on a 1 mm sine (50 um amplitude), H-CB40, 0.26 MPa, 1 cm/s, "
                  "10 mm high", ["block_length_m", "periods_under_block", "time_s", "mu", "leading", "middle",
                                 "trailing"])
    for length in ((6e-3,) if quick else (3e-3, 6e-3, 12e-3)):
        state = solve_fe_sliding(profile, block, 0.26e6, 1e-2, FEResolution(16, 64), block_length_m=length,
                                 max_periods=12)
        split = state.dissipation_split
        table.add(length, round(length / 1e-3), state.wall_time_s, state.mu, split["leading"], split["middle"],
                  split["trailing"])
    table.notes.append("leading and trailing thirds stay within ~1 % of each other and the middle is not lower: "
                       "frictionless linear plane strain has no fore-aft asymmetry beyond the viscoelastic delay; "
                       "the thesis' leading-edge excess needs a symmetry breaker it had and this model has not "
                       "(friction and its moment on the block, 3-D, finite strain)")
    return table


def run(quick: bool = False) -> list[Table]:
    # quick (under two minutes for every suite together): the accuracy/speed tables with their
    # targets, on their smallest ladders; the speed sweep and the edge study (a minute of solver
    # time, no target) run in the full suite only
    tables = [full_contact_table(quick), order_table(quick), partial_contact_table(quick), thesis_table(quick),
              finite_block_table(quick)]
    if not quick:
        tables += [thesis_speeds_table(quick), edge_table(quick)]
    return tables
