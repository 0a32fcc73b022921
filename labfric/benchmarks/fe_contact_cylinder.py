"""Benchmark: Vollebregt's CONTACT program on two viscoelastic cylinders rolling on each other
(suite ``fe``, issue 21), against labfric's spectral solver, the steady FE on a deep block and
Hunter's semi-analytical half-space solution (``labfric.contact.analytic.hunter_solution``).

The reference (cited, not computed here)
----------------------------------------
The public CONTACT repository (github.com/eve70a/CONTACT) holds the input deck
``examples/visc_cylindr.inp`` (user guide section 5.4, after G. Wang and K. Knothe, "Stress
analysis for rolling contact between two viscoelastic cylinders", J. Appl. Mech. 60 (1993)
310-317) and CONTACT's own output for it, ``examples/visc_cylindr.ref_out``, read at commit
d431cdbd125084c79bd59df83b4ac4c63c570ac9 (CONTACT open revision 2707, 2025-07-23; the listing at
commit 424e4e6077facc8ac54d70114caf6a1dc2c1e931, revision 2356 of 2023, has the same figures).
The deck: two identical cylinders R1 = R2 = 100 mm (combined R = 50 mm: the undeformed distance
0.01 x^2 per mm), PA6 with G = 1143 MPa, nu = 0.4, Kalker's viscoelastic model with fg = 1 and
creep time tau_C = 0, 0.009, 0.045, 2 s (cases 1-4), and the elastic cases G = 571.5 and 1143 MPa
(5, 6); FN = 600 N/mm, rolling speed 1000 mm/s, steady rolling with FX / (f FN) = -0.6, f = 0.3;
a 2-D strip of 99 elements of 0.16 mm (the first one centred at x = -7.92 mm; one element
row 1000 mm long). From ``ref_out`` per case: PMAX (MPa, the largest element pressure) and the
contact elements (the "form of the contact" line): 11-90, 26-87, 26-82, 23-78, 11-90, 23-78.
(XC1 is the first element's centre: only so do the elastic cases' Hertz contacts, a = 6.333 and
4.478 mm, cover elements 11-90 and 23-78.) CONTACT does not list the pressures themselves, nor a
rolling resistance, so mu_hys has no CONTACT figure; its APPROACH is that of the 1000 mm strip of
a 3-D half-space (the 2-D approach is defined only up to a constant) and its elastic energy,
creepage and frictional power belong to the tangential problem: those are not compared.

The same problem for labfric (derivation)
-----------------------------------------
1. Decoupling. The two bodies are of one material, so Kalker's difference parameter K is 0
   (``AK 0.000`` in the listing): the tangential tractions do not displace the surfaces normally
   and the normal problem (pressure, contact) is independent of the traction and the creepage.
2. Kalker's 3-parameter model (CONTACT's ``m_visc.f90``: glassy compliance 1/G, secondary
   compliance fg/G, creep time tau_C, Poisson's ratio constant): the shear creep compliance
   J(t) = [1 + fg (1 - exp(-t / tau_C))] / G, i.e. J*(w) = [1 + fg / (1 + i w tau_C)] / G and
   G*(w) = 1 / J*(w) = G_r + (G - G_r) i w tau / (1 + i w tau) with G_r = G / (1 + fg) and
   tau = tau_C / (1 + fg): a standard linear solid, as a Prony series G0 = G, g_1 = fg / (1 + fg),
   tau_1 = tau_C / (1 + fg), g_inf = 1 / (1 + fg). tau_C = 0 is the relaxed (rubbery) solid
   (CONTACT: "GV 571.5"), the same as case 5.
3. Rolling. Both cylinders roll at V = 1 m/s (the creepage ~1e-2 changes the material speeds by
   1 %, which CONTACT's viscoelastic coefficients ignore as well: VT = V tau_C for both bodies),
   so the material of each passes through the contact at V and a point's history lies upstream
   at the distance V t. The normal surface displacements of the two bodies are equal and add:
   each has the plane-strain compliance (1 - nu^2)/E = (1 - nu) J(t) / 2, so the pair is ONE
   half-space of twice that, 1/E*(t) = (1 - nu) J(t), against a rigid cylinder: E*_glassy =
   G / (1 - nu) = 1905 MPa, E*_relaxed = 952.5 MPa (Hertz with these: pmax 85.303 and 60.318 MPa,
   CONTACT's elastic cases 6 and 5: 85.29 and 60.32 at the element centres). Hence: a rigid parabolic cylinder of R = 50 mm sliding (frictionless)
   at 1 m/s on a viscoelastic half-space with that E*(w) -- Hunter's (1961) problem. labfric
   gives it as the incompressible shear series G_eq(w) = G*(w) / (4 (1 - nu)) (E* = 4 G_eq), which
   is exact for the half-space (only E* enters) and lets the FE (elastic bulk) pose it too.
4. Direction. CONTACT rolls towards +x, so the material enters the contact at +x; labfric's rubber
   moves in +x and enters at -x: x_labfric = -x_CONTACT (the contact shifts towards the leading
   edge, +x in CONTACT's listing; its slip zone, at the trailing edge in Carter's theory, sits at
   the small x).

What is compared, and what tolerance means something
----------------------------------------------------
* PMAX: labfric's pressure sampled at CONTACT's element centres (the grid mirrored), its maximum
  against CONTACT's. CONTACT prints 4 digits (+-6e-5 relative); its piecewise-constant elements
  put the elastic cases within 1e-4 of Hertz sampled the same way; the viscoelastic influence
  numbers are quadratures to a requested 1e-3 relative (DQAGI, ``epsrel = 1.0d-03``, of the
  delayed part). Target 0.02 % (the brief's claim) where that is meaningful: the pressure maximum.
* The contact: its ends to one element (0.16 mm, 1.6-1.8 % of the width): the edge of labfric's
  contact within 0.16 mm of the centre of CONTACT's outermost contact element at each end. A
  0.02 % statement about the width would be below CONTACT's resolution.
* mu_hys (the rolling resistance F_x / F_N = -x_centroid / R): no CONTACT figure; the spectral
  method and the FE against Hunter's semi-analytical solution of the isolated half-space.

Measured (the full table): pmax within 7.0e-5 .. 1.6e-4 of CONTACT in all six cases (the largest,
case 4, tau_C = 2 s), while the spectral method and Hunter agree on the same sampled maximum to
< 1e-5: what remains is CONTACT's (its elements, its quadratures, its 4 digits). Every contact end
within one element. mu: spectral within 8e-5 (0.009 s), 7e-5 (0.045 s), 2.7e-3 (2 s) of Hunter;
the FE on the 0.4 m block within 7.3e-4 and 7.3e-3 of Hunter (8e-6 and 4.8e-4 of the spectral
method on its block: the rest is the depth), 2-3 s each. So "the spectral solver agrees with
CONTACT's viscoelastic cylinder within 0.02 %" holds for the pressure maximum, the one quantity
CONTACT lists that can be compared at that level; the contact agrees to CONTACT's element, and
the rolling resistance cannot be compared with CONTACT at all (it is checked against Hunter).

labfric's set-up, and the errors that belong to it
--------------------------------------------------
* Spectral: a periodic array of parabolic cylinders on the half-space (``height_m=None``), period
  L. The period matters twice: the neighbours' elastic fields (error ~ (a/L)^2) and the material's
  memory, which reaches V tau_C upstream (2 m for tau_C = 2 s): the rubber must forget the last
  cylinder before it meets the next. Measured (mu against Hunter): tau_C = 0.009 s: -1.4e-3 at
  L = 0.4 m, -8e-5 at 1.6 m; 0.045 s: -1.7e-2, -1.0e-3, -7e-5 at 0.4, 1.6, 6.4 m; 2 s: -0.44, -0.23,
  -5.5e-2, -3.4e-3 at 0.4, 1.6, 6.4, 25.6 m. So L = 1.6 m for tau_C <= 0.009 s, 6.4 m for 0.045 s,
  25.6 m for 2 s (the grid keeps about 25-50 um points, a ~ 5 mm).
* FE (steady, ``labfric.contact.fe_steady`` through ``solve_hysteresis``, method=fe, tolerance
  0.01): a block of depth H bonded to a rigid back, period 2 H, standing in for the half-space.
  The depth's own error is measured by the spectral method on the same block (mu against Hunter,
  tau_C = 0.009 / 0.045 s): H = 0.05 m -4.0e-2 / -0.25, 0.1 m -1.1e-2 / -9.6e-2, 0.2 m -2.9e-3 /
  -2.8e-2, 0.4 m -7.2e-4 / -7.8e-3. H = 0.4 m (80 contact half-widths) is used. Case 4 (tau_C = 2 s)
  has no FE row: its memory needs a period of some 25 m, a contact 1/2800 of it.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from labfric.bench import Table

# CONTACT's deck (examples/visc_cylindr.inp), SI units
SHEAR_MODULUS_PA = 1143e6          # G of each body (glassy)
FG = 1.0                           # secondary compliance / glassy compliance
POISSON = 0.4
RADIUS_M = 0.05                    # combined: R1 R2 / (R1 + R2), 100 mm each
LOAD_N_PER_M = 600e3               # 600 N/mm
SPEED_M_S = 1.0                    # VELOC 1000 mm/s
FIRST_CENTRE_M, ELEMENT_M, ELEMENTS = -7.92e-3, 0.16e-3, 99

#: CONTACT's results (examples/visc_cylindr.ref_out, commit d431cdbd): case -> (tau_C s, glassy
#: shear modulus Pa or None for the viscoelastic G above with fg, elastic?, first and last contact
#: element (1-based), PMAX MPa)
CONTACT_CASES = {
    1: (0.0, SHEAR_MODULUS_PA, False, 11, 90, 60.32),
    2: (0.009, SHEAR_MODULUS_PA, False, 26, 87, 78.74),
    3: (0.045, SHEAR_MODULUS_PA, False, 26, 82, 84.72),
    4: (2.0, SHEAR_MODULUS_PA, False, 23, 78, 85.31),
    5: (0.0, 571.5e6, True, 11, 90, 60.32),
    6: (0.0, 1143e6, True, 23, 78, 85.29),
}

#: the spectral method's period per creep time (m; see the module docstring) and grid points
SPECTRAL_PERIOD_M = {0.0: 1.6, 0.009: 1.6, 0.045: 6.4, 2.0: 25.6}
#: ... and grid spacing (m): 24 um, 49 um on the 25.6 m period (2^19 points; 2^20 moved mu by 7e-4
#: and took 22 s instead of 10)
SPECTRAL_SPACING_M = {0.0: 25e-6, 0.009: 25e-6, 0.045: 25e-6, 2.0: 50e-6}
#: the FE's deep block (m); the period is twice it
FE_DEPTH_M = 0.4


class ParabolicCylinders:
    """z = -s^2 / (2 R), s the distance to the nearest cylinder axis (period L): the quadratic
    undeformed distance of CONTACT's deck, as a periodic ``labfric.contact.substrates`` profile
    (duck-typed: period_m, height, slope, top_m, describe)."""

    exactly_periodic = True
    notes: tuple[str, ...] = ()

    def __init__(self, period_m: float, radius_m: float = RADIUS_M):
        self.period_m, self.radius = float(period_m), float(radius_m)
        self.wavelengths_m = (self.period_m,)
        self.smallest_wavelength_m = self.period_m
        self.top_m = 0.0

    def _s(self, x):
        return np.mod(np.asarray(x, float) + 0.5 * self.period_m, self.period_m) - 0.5 * self.period_m

    def height(self, x):
        return -self._s(x) ** 2 / (2.0 * self.radius)

    def slope(self, x):
        return -self._s(x) / self.radius

    def sample(self, n: int):
        x = np.arange(n) * (self.period_m / n)
        return x, self.height(x), self.slope(x)

    def describe(self) -> str:
        return f"parabolic cylinders R = {self.radius:g} m, period {self.period_m:g} m"


def equivalent_series(tau_c: float, glassy_shear_Pa: float = SHEAR_MODULUS_PA, fg: float = FG):
    """The incompressible shear Prony series whose plane-strain modulus 4 G_eq(w) is the pair's
    E*(w) = G*(w) / (1 - nu) (see the module docstring); tau_c = 0 or fg = 0: elastic (relaxed)."""
    from labfric.models.viscoelastic import PronySeries

    scale = 1.0 / (4.0 * (1.0 - POISSON))
    if tau_c <= 0.0 or fg <= 0.0:
        return PronySeries.from_arrays(glassy_shear_Pa / (1.0 + fg) * scale, [], [], 1.0)
    return PronySeries.from_arrays(glassy_shear_Pa * scale, [fg / (1.0 + fg)], [tau_c / (1.0 + fg)],
                                   1.0 / (1.0 + fg))


def equivalent_sls(tau_c: float, glassy_shear_Pa: float = SHEAR_MODULUS_PA, fg: float = FG):
    """The same material as ``labfric.contact.analytic.StandardLinearSolid`` (plane strain)."""
    from labfric.contact.analytic import StandardLinearSolid

    E_glassy = glassy_shear_Pa / (1.0 - POISSON)
    if tau_c <= 0.0:
        return StandardLinearSolid(E_glassy / (1.0 + fg), E_glassy / (1.0 + fg), 1.0)
    return StandardLinearSolid(E_glassy / (1.0 + fg), E_glassy, tau_c / (1.0 + fg))


def element_centres_m() -> np.ndarray:
    """CONTACT's element centres in labfric's frame (mirrored: x_labfric = -x_CONTACT), element 1
    first."""
    return -(FIRST_CENTRE_M + ELEMENT_M * np.arange(ELEMENTS))


def contact_ends_m(first: int, last: int) -> tuple[float, float]:
    """The centres of CONTACT's outermost contact elements in labfric's frame: (upstream, where the
    rubber enters = CONTACT's leading element ``last``; downstream = ``first``)."""
    centres = element_centres_m()
    return float(centres[last - 1]), float(centres[first - 1])


def spectral_state(tau_c: float, glassy_shear_Pa: float = SHEAR_MODULUS_PA, fg: float = FG,
                   period_m: float | None = None, depth_m: float | None = None, spacing_m: float | None = None):
    """labfric's spectral solution of the equivalent problem: (SteadyContact, wall s)."""
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact

    period = period_m or SPECTRAL_PERIOD_M[tau_c]
    spacing = spacing_m or SPECTRAL_SPACING_M.get(tau_c, 25e-6)
    n = 1 << max(10, math.ceil(math.log2(period / spacing)))
    block = ViscoelasticBlock(equivalent_series(tau_c, glassy_shear_Pa, fg), 0.5, depth_m)
    t0 = time.perf_counter()
    state = solve_steady_contact(ParabolicCylinders(period), block, LOAD_N_PER_M / period, SPEED_M_S, n, tol=1e-10)
    return state, time.perf_counter() - t0


def pressure_at(state, x_m) -> np.ndarray:
    """The spectral pressure (Pa) at x (m, about the cylinder at x = 0), linearly interpolated."""
    L = float(state.x_m[-1] + state.x_m[1])
    s = np.mod(state.x_m + 0.5 * L, L) - 0.5 * L
    order = np.argsort(s)
    return np.interp(x_m, s[order], state.pressure_Pa[order])


def loaded_ends_m(state) -> tuple[float, float]:
    """The outermost loaded grid points of the contact about x = 0 (m)."""
    L = float(state.x_m[-1] + state.x_m[1])
    s = np.mod(state.x_m + 0.5 * L, L) - 0.5 * L
    on = state.pressure_Pa > 0.0
    return float(s[on].min()), float(s[on].max())


def _fe(tau_c: float):
    """mu_hys by the steady FE on the deep block, and the spectral mu on the same block."""
    from labfric.contact import solve_hysteresis
    from labfric.contact.hysteresis import HysteresisProblem
    from labfric.errors import InputError

    series = equivalent_series(tau_c)
    period = 2.0 * FE_DEPTH_M
    problem = HysteresisProblem(material=series, series=series, terms=[ParabolicCylinders(period)],
                                pressure_Pa=LOAD_N_PER_M / period, speeds_m_s=[SPEED_M_S], method="fe",
                                method_reason="benchmark", block_height_m=FE_DEPTH_M, tolerance=0.01)
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        data = solve_hysteresis(problem).data
        mu, estimate = data["mu_hys"][0], data["error_estimate"]
    except InputError as refusal:
        mu, estimate = f"refused: {refusal}", float("nan")
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    same_block = spectral_state(tau_c, period_m=period, depth_m=FE_DEPTH_M)[0].mu
    return mu, estimate, same_block, wall, cpu


def contact_table(quick: bool = False) -> Table:
    from labfric.contact.analytic import hunter_solution

    cases = (2,) if quick else (1, 2, 3, 4, 5, 6)
    centres = element_centres_m()
    residual = 0.0
    table = Table("CONTACT (Vollebregt): two viscoelastic PA6 cylinders rolling, R = 50 mm combined, 600 N/mm, "
                  "1 m/s (examples/visc_cylindr of github.com/eve70a/CONTACT) against the spectral method, "
                  "Hunter's half-space and the steady FE on a 0.4 m block",
                  ["case", "tau_C_s", "pmax_contact_MPa", "pmax_spectral_MPa", "pmax_rel", "pmax_hunter_MPa",
                   "ends_contact_mm", "ends_spectral_mm", "ends_within_element", "period_m", "mu_hunter",
                   "mu_spectral", "mu_spectral_rel", "mu_fe", "mu_fe_rel", "depth_error", "fe_vs_same_block", "fe_wall_s",
                   "spectral_wall_s"])
    for case in cases:
        tau_c, G, elastic, first, last, pmax = CONTACT_CASES[case]
        fg = 0.0 if elastic else FG
        state, wall = spectral_state(tau_c, G, fg)
        p_spectral = float(pressure_at(state, centres).max()) / 1e6
        with warnings.catch_warnings():
            # tau_C = 2 s: quad reports round-off in the edge condition's tail integrals; the
            # solution's own check (the leading-edge residual, 3e-9 there) is kept in a note
            warnings.simplefilter("ignore")
            hunter = hunter_solution(equivalent_sls(tau_c, G, fg), RADIUS_M, LOAD_N_PER_M, SPEED_M_S)
        residual = max(residual, hunter.residual)
        p_hunter = float(hunter.pressure(centres).max()) / 1e6
        up, down = contact_ends_m(first, last)
        lo, hi = loaded_ends_m(state)
        within = abs(lo - up) < ELEMENT_M and abs(hi - down) < ELEMENT_M
        mu_rel = abs(state.mu / hunter.mu - 1.0) if hunter.mu else float("nan")   # elastic: mu = 0
        fe = ("-", float("nan"), float("nan"), float("nan"), float("nan"))
        if not elastic and 0.0 < tau_c < 1.0:
            mu_fe, _, same_block, fe_wall, _ = _fe(tau_c)
            depth_error = abs(same_block / hunter.mu - 1.0)    # the spectral method on the FE's block
            fe = (mu_fe, abs(mu_fe / hunter.mu - 1.0), depth_error, abs(mu_fe / same_block - 1.0), fe_wall) \
                if isinstance(mu_fe, float) else (mu_fe, float("nan"), depth_error, float("nan"), fe_wall)
        # pressures as text with 5 digits: the comparison is at 1e-4, the table's floats show 4
        table.add(case, tau_c, f"{pmax:.2f}", f"{p_spectral:.3f}", abs(p_spectral / pmax - 1.0), f"{p_hunter:.3f}",
                  f"{-up * 1e3:.2f}..{-down * 1e3:.2f}", f"{-lo * 1e3:.3f}..{-hi * 1e3:.3f}", within,
                  float(state.x_m[-1] + state.x_m[1]), hunter.mu, state.mu, mu_rel, *fe, wall)
    table.notes.append("ends: CONTACT's frame (x towards the rolling direction, the leading edge at the larger x); "
                       "ends_contact_mm = the centres of the outermost contact elements (0.16 mm apart), "
                       "ends_spectral_mm = the outermost loaded points of the spectral grid (25 um)")
    table.notes.append("pmax_spectral / pmax_hunter: sampled at CONTACT's element centres; CONTACT prints 4 digits "
                       "(+-6e-5), its elastic cases sit within 1e-4 of Hertz sampled so, and its viscoelastic "
                       "influence numbers are quadratures to epsrel 1e-3 (m_visc.f90)")
    table.notes.append("mu: no CONTACT figure (the listing has no pressures and no rolling resistance); spectral "
                       "and FE against Hunter's semi-analytical isolated half-space; the FE on a 0.4 m block (period "
                       "0.8 m); depth_error = the spectral method on that block against Hunter (the depth's own "
                       "error), fe_vs_same_block = the FE against it (the FE's own error)")
    table.notes.append("cases 5, 6: elastic (Hertz: pmax 60.318 / 85.303 MPa at the centre); case 1 (tau_C = 0) is "
                       "the relaxed solid, the same as case 5; case 4 has no FE row (its memory V tau_C = 2 m "
                       "needs a period of ~25 m)")
    table.notes.append(f"Hunter's solutions: leading-edge residual at most {residual:.1e}")
    table.notes.append("the brief's 'within 0.02 % of CONTACT' is supported for pmax only: the contact is compared "
                       "to CONTACT's element (0.16 mm) and mu has no CONTACT figure")
    rows = table.rows
    table.target("pmax within 0.02 % of CONTACT", all(r[4] < 2e-4 for r in rows),
                 ", ".join(f"case {r[0]}: {r[4]:.2e}" for r in rows))
    table.target("contact ends within one element (0.16 mm) of CONTACT's", all(r[8] for r in rows),
                 ", ".join(f"case {r[0]}: {'yes' if r[8] else 'no'}" for r in rows))
    visco = [r for r in rows if r[10]]
    table.target("spectral mu within 0.5 % of Hunter's half-space", all(r[12] < 5e-3 for r in visco),
                 ", ".join(f"case {r[0]}: {r[12]:.2e}" for r in visco))
    fe_rows = [r for r in rows if isinstance(r[13], float)]
    table.target("FE on the 0.4 m block within 1 % of Hunter", bool(fe_rows) and all(r[14] < 0.01 for r in fe_rows),
                 ", ".join(f"case {r[0]}: {r[14]:.2e} ({r[17]:.1f} s)" for r in fe_rows))
    return table


def run(quick: bool = False) -> list[Table]:
    # quick: case 2 (tau_C = 0.009 s, the most viscous) only, about 10 s; every case in the full run
    return [contact_table(quick)]
