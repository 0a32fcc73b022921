"""Benchmark of the finite-strain time-domain FE solver ``labfric.contact.fe_finite`` (suite ``fe``,
part ``finite``), beside the small-strain linear solver ``labfric.contact.fe``.

1. The thesis case: H-CB40 (Table 18 Prony series, Table 10 Yeoh as the relaxed response),
   multi-indenter (2 mm wavelength, 2 mm height, 210 um tip radius), 0.26 MPa, 10 mm block,
   v = 1 cm/s: a resolution ladder (P2 elements per period, 4 time steps per element), each rung's
   run time, mu_hys (tangential force and dissipation), contact fraction and indentation, the
   change from the previous rung (the self-convergence error estimate) and the linear solver's
   result at the same resolution, so the user sees how much finite strain changes the answer.
   Issue 6 target: converged to 2 % in under 60 s.
2. The relaxed static indentation against pressure: linear, finite-strain neo-Hooke (the same
   relaxed modulus 2 C10) and Yeoh; at small pressure all three agree (the small-strain limit),
   at large pressure the Yeoh stiffening shows.
3. The small-strain limit in sliding: full contact on a 0.57 um sinusoid, standard linear solid
   at the loss peak, against the closed form mu = k h^2 Im K/(2 p0) (Carbone & Mangialardi 2008).
"""

from __future__ import annotations

import math
import time

from labfric.bench import Table


def _thesis_case():
    from labfric.contact.fe_finite import Yeoh
    from labfric.contact.spectral import ViscoelasticBlock
    from labfric.contact.substrates import parse_substrate
    from labfric.models.viscoelastic import PronySeries

    profile = parse_substrate("multi-indenter")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    return profile, block, Yeoh.from_table10("H-CB40")


def thesis_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_sliding
    from labfric.contact.fe_finite import solve_fe_finite_sliding
    from labfric.contact.spectral import solve_steady_contact

    profile, block, yeoh = _thesis_case()
    v, p0 = 1e-2, 0.26e6
    spectral = solve_steady_contact(profile, block, p0, v, 16384, tol=1e-9)
    table = Table("hysteresis FE, finite strain: H-CB40 (Table 18 + Yeoh Table 10) on the multi-indenter, "
                  "0.26 MPa, 10 mm block, v = 1 cm/s",
                  ["elements_per_period", "steps_per_period", "dofs", "time_s", "mu_finite", "mu_energy",
                   "energy_balance", "change_vs_finest", "contact_fraction", "indentation_um", "periods",
                   "mu_linear", "linear_error_vs_spectral", "finite_over_linear_mu", "finite_over_linear_area",
                   "finite_over_linear_indentation", "linear_time_s", "tensile_share_max"])
    # one mesh family (the column count halves with depth, so 32, 48 and 64 are alike; 40 is not)
    ladder = (32, 48) if quick else (32, 48, 64)
    rows = []
    for elements in ladder:
        resolution = FEResolution(elements, 4 * elements)
        try:
            state = solve_fe_finite_sliding(profile, block, p0, v, resolution, yeoh=yeoh)
        except RuntimeError as error:   # report a failed rung instead of hiding it
            table.notes.append(f"{elements} elements per period: failed ({error})")
            continue
        linear = solve_fe_sliding(profile, block, p0, v, resolution)
        rows.append((elements, state, linear))
    finest = rows[-1][1].mu if rows else float("nan")
    for elements, state, linear in rows:
        table.add(elements, 4 * elements, state.n_dofs, state.wall_time_s, state.mu, state.mu_energy,
                  state.energy_balance, abs(state.mu / finest - 1.0), state.contact_fraction,
                  state.indentation_mean_m * 1e6, state.periods, linear.mu, abs(linear.mu / spectral.mu - 1.0),
                  state.mu / linear.mu, state.contact_fraction / linear.contact_fraction,
                  state.indentation_mean_m / linear.indentation_mean_m, linear.wall_time_s,
                  state.contact_tensile_max)
    table.notes.append(f"spectral (linear, converged, 16384 points): mu = {spectral.mu:.5f}, contact fraction "
                       f"{spectral.contact_fraction:.4f}, indentation {spectral.indentation_mean_m * 1e6:.2f} um; "
                       "linear_error_vs_spectral shows the discretisation error of this mesh and step family")
    table.notes.append("change_vs_finest: |mu_h / mu_finest - 1| of the finite-strain ladder")
    table.notes.append("linear: labfric.contact.fe (small strain, same relaxed modulus 2 C10, same mesh and steps)")
    table.notes.append("tensile_share_max: the largest tensile nodal contact force admitted at a step (share of the "
                       "load; the P2 node-to-surface artefact at the contact edges, see contact_fe_finite)")
    table.notes.append("meshes coarser than 32 elements per period do not resolve the contact (about 3 elements "
                       "wide) and the contact Newton fails there")
    # the finest rung is the reference of change_vs_finest, so the target is read off the rungs below it
    table.target("converged to 2 % (change against the finest mesh) in under 60 s",
                 any(r[7] < 0.02 and r[3] < 60 for r in table.rows[:-1]) if len(table.rows) > 1 else None,
                 ", ".join(f"{r[0]} el.: {r[7]:.2%} in {r[3]:.0f} s" for r in table.rows))
    return table


def static_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution, solve_fe_static
    from labfric.contact.fe_finite import solve_fe_finite_static

    profile, block, yeoh = _thesis_case()
    pressures = [0.026e6, 0.1e6, 0.26e6] if quick else [0.026e6, 0.1e6, 0.26e6, 0.5e6]
    elements = 32 if quick else 48
    resolution = FEResolution(elements, 4 * elements)
    t0 = time.perf_counter()
    linear = solve_fe_static(profile, block, pressures, resolution)
    t_linear = time.perf_counter() - t0
    t0 = time.perf_counter()
    neo = solve_fe_finite_static(profile, block, pressures, resolution)
    t_neo = time.perf_counter() - t0
    t0 = time.perf_counter()
    finite = solve_fe_finite_static(profile, block, pressures, resolution, yeoh=yeoh)
    t_yeoh = time.perf_counter() - t0
    table = Table(f"hysteresis FE, finite strain: relaxed static indentation of H-CB40 on the multi-indenter, "
                  f"{elements} elements per period",
                  ["pressure_MPa", "indentation_linear_um", "indentation_neo_hooke_um", "indentation_yeoh_um",
                   "yeoh_over_linear", "area_linear", "area_neo_hooke", "area_yeoh"])
    for p, a, b, c in zip(pressures, linear, neo, finite):
        table.add(p / 1e6, a["indentation_m"] * 1e6, b["indentation_m"] * 1e6, c["indentation_m"] * 1e6,
                  c["indentation_m"] / a["indentation_m"], a["contact_area_fraction"], b["contact_area_fraction"],
                  c["contact_area_fraction"])
    table.notes.append(f"wall time for all pressures: linear {t_linear:.2f} s, neo-Hooke {t_neo:.2f} s, "
                       f"Yeoh {t_yeoh:.2f} s")
    table.notes.append("area: the linear solver's fraction of the undeformed surface; the finite-strain one "
                       "measures the contact in the current x (the rubber stretches around the tips)")
    return table


def small_strain_table(quick: bool = False) -> Table:
    from labfric.contact.fe import FEResolution
    from labfric.contact.fe_finite import solve_fe_finite_sliding
    from labfric.contact.spectral import ViscoelasticBlock
    from labfric.contact.substrates import SineProfile
    from labfric.models.viscoelastic import PronySeries

    g_inf_abs, g_1, tau = 1.0e6, 9.0e6, 1.0e-2
    g0 = g_inf_abs + g_1
    material = PronySeries.from_arrays(g0, [g_1 / g0], [tau], g_inf_abs / g0)
    wavelength, p0 = 2e-3, 0.3e6
    k = 2 * math.pi / wavelength
    H = 1.0 / k
    s = k * H
    S = (math.sinh(2 * s) - 2 * s) / (math.cosh(2 * s) + 2 * s * s + 1.0)
    h = 0.5 * p0 / abs(2.0 * g0 * k / S)
    v = math.sqrt(g0 / g_inf_abs) / tau / k
    wt = k * v * tau
    G = g_inf_abs + g_1 * wt * wt / (1 + wt * wt) + 1j * g_1 * wt / (1 + wt * wt)
    expected = k * h * h * (2.0 * G * k / S).imag / (2 * p0)
    table = Table("hysteresis FE, finite strain: small-strain limit, full contact on a 0.57 um sinusoid, SLS at "
                  "the loss peak, layer kH = 1",
                  ["elements_per_period", "steps_per_period", "time_s", "mu_rel_error", "energy_balance", "periods"])
    for elements in ((16,) if quick else (16, 32)):
        state = solve_fe_finite_sliding(SineProfile(wavelength, h), ViscoelasticBlock(material, 0.5, H), p0, v,
                                        FEResolution(elements, 4 * elements))
        table.add(elements, 4 * elements, state.wall_time_s, abs(state.mu / expected - 1), state.energy_balance,
                  state.periods)
    table.notes.append("closed form mu = k h^2 Im K/(2 p0), K = 2 G* k / S(kH, 1/2)")
    return table


def run(quick: bool = False) -> list[Table]:
    # the finite-strain thesis ladder takes over ten minutes: never in quick mode
    return ([] if quick else [thesis_table(quick)]) + [static_table(quick), small_strain_table(quick)]
