"""Hysteresis friction of a rubber block on a rigid substrate, from a problem to a result: the
driver behind ``labfric.contact.solve_hysteresis``.

A ``HysteresisProblem`` is the material (a Prony series, or a ``ShiftedModulus`` around one at the
test temperature), the substrate (one profile per length scale), the load and speeds, the block
and the numerical choices (method, tolerance, resolution). ``solve_hysteresis`` checks it, runs
the steady-state spectral method (``contact.spectral``) or the time-domain FE method
(``contact.fe_curve`` over ``contact.fe`` / ``contact.fe_finite``) and returns a
``HysteresisSolution``: the result keys of the CLI contract (mu_hys, contact_area_fraction,
indentation, error_estimate, dissipation_profile, ...), the solver states behind them, the notes
and the warnings among them. ``choose_method`` says which method applies and why.

Several length scales: ``scales="combined"`` solves the summed profile in one contact problem;
``"separate"`` is the thesis' superposition (4.3.2): each scale alone at the nominal pressure and
the mu added (spectral method only).
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from labfric.errors import InputError

__all__ = ["HysteresisProblem", "HysteresisSolution", "solve_hysteresis", "choose_method", "PROFILE_POINTS_IN_RESULT"]

PROFILE_POINTS_IN_RESULT = 256



class Note(str):
    """A solver note with its level, chosen where the note is made: 'warning' when the result is
    less reliable than asked (it goes to the result's warnings), else 'info'."""

    level = "info"


def _warn(text: str) -> Note:
    note = Note(text)
    note.level = "warning"
    return note


#: notes made outside this module come as plain text until their makers give them a level (the
#: profile cleaning of contact/substrates.py, the material checks of plugins/hysteresis.py): these
#: words mark the warnings among them
_UNTAGGED_WARNINGS = ("dropped", "duplicate", "differs from the Prony", "small-strain")
#: the top of the small-strain FE ladder (P2 elements per substrate period): the former fixed
#: default; one rung more cost 30 times as much on a narrow contact (600 s) and still missed 5 %
FE_LADDER_MAX = 64
#: nominal strain p / (3 G) above which a linear (small-strain) solution says little
SMALL_STRAIN_LIMIT = 0.1


@dataclass
class HysteresisProblem:
    """What ``solve_hysteresis`` needs. ``material``: what the solver sees (a ``PronySeries`` or a
    ``ShiftedModulus`` around ``series``); ``series``: the Prony series itself (G0, g_inf and its
    terms go into the result); ``terms``: the substrate's profiles, one per length scale;
    ``method`` / ``method_reason``: from ``choose_method``. ``yeoh``: a ``contact.fe_finite.Yeoh``
    for the finite-strain FE method. ``substrate``, ``material_info``, ``temperature`` and
    ``hyperelastic_info`` describe where the inputs came from and are copied into the result."""

    material: Any
    series: Any
    terms: Sequence[Any]
    pressure_Pa: float
    speeds_m_s: Sequence[float]
    method: str
    method_reason: str
    poisson: float = 0.5
    block_height_m: float | None = 10e-3
    block_length_m: float | None = None
    tolerance: float = 0.01
    resolution: int | None = None
    workers: int = 1
    scales: str = "combined"
    static: bool = False
    static_pressures_Pa: Sequence[float] | None = None
    depth_points: int = 50
    yeoh: Any = None
    substrate: str = ""
    material_info: dict = field(default_factory=dict)
    temperature: dict = field(default_factory=dict)
    hyperelastic_info: dict | None = None
    notes: list[str] = field(default_factory=list)
    #: hears where the solver is ('spectral rung 3: 4096 points per period ...'); None: silent
    progress: Any = None
    #: with ``static``: the data of an upstream spectral hysteresis result of this same problem
    #: (material, substrate, pressure, block, speeds): its sliding curve is taken as it is and only
    #: the static curve is computed, at its resolution (a scene's static step re-solved the ladder)
    sliding: dict | None = None


@dataclass
class HysteresisSolution:
    """``data``: the result keys; ``states``: the per-speed solver states (at the largest scale, or
    of the FE curve) for tables and figures; ``warnings``: the notes that make the result less
    reliable than asked."""

    data: dict
    states: list
    warnings: list[str]


def choose_method(method: str | None, terms, block_length_m: float | None = None,
                  finite_strain: bool = False) -> tuple[str, str]:
    """(method, reason); InputError when the requested method cannot handle the problem. ``auto``
    takes the spectral method when its assumptions hold (a periodic substrate, an infinitely long
    block) and the time-domain FE method otherwise."""
    method = method or "auto"
    failures = []
    length = block_length_m
    if length is not None:
        failures.append(f"the block has a finite length (block_length={length:g} m): its leading and trailing "
                        "edges (thesis 4.3.4) break the periodicity the spectral method relies on")
    aperiodic = [t.describe() for t in terms if not getattr(t, "periodic", True)]
    if aperiodic:
        failures.append(f"the substrate is not periodic ({', '.join(aperiodic)})")
    if finite_strain:
        if method == "spectral":
            raise InputError("finite_strain=true needs method=fe (or auto): the spectral method is linear, small strain")
        return "fe", ("fe: finite strain requested; time-domain finite elements at large strain (total Lagrangian "
                      "P2/P1 mixed u-p, Yeoh relaxed energy with Prony internal variables on its isochoric stress, "
                      "frictionless node-to-surface contact by a semi-smooth Newton method)")
    if method == "fe":
        return "fe", ("fe: requested; finite elements (mixed u-p, Prony internal variables, frictionless "
                      "unilateral contact)")
    if failures:
        if method == "spectral":
            raise InputError(f"method=spectral does not apply: {'; '.join(failures)}; use method=fe "
                             "(the time-domain FE method) or method=auto")
        return "fe", ("fe: the spectral method's assumptions do not hold - " + "; ".join(failures)
                      + "; the time-domain FE method handles a finite block and any substrate")
    measured = any(not t.exactly_periodic for t in terms)
    reason = ("spectral: its assumptions hold - "
              + ("a measured profile made periodic (end-point line removed)" if measured else "a periodic substrate")
              + ", an infinitely long block (no block_length), linear viscoelasticity (a Prony series)")
    if method == "spectral":
        reason = "spectral: requested; " + reason.split(" - ", 1)[1]
    return "spectral", reason


def solve_hysteresis(problem: HysteresisProblem) -> HysteresisSolution:
    """mu_hys(v), contact area, indentation, error estimate and dissipation profile of ``problem``
    (InputError for a problem that makes no sense)."""
    from labfric.contact.spectral import ViscoelasticBlock

    t0 = time.perf_counter()
    p = problem
    notes = list(p.notes)
    pressure, speeds, poisson, height, tolerance = p.pressure_Pa, list(p.speeds_m_s or []), p.poisson, \
        p.block_height_m, p.tolerance
    if pressure is None or not pressure > 0.0:
        raise InputError(f"pressure must be > 0 Pa, got {pressure}")
    if not speeds or any(not (v >= 0.0 and math.isfinite(v)) for v in speeds):
        raise InputError(f"speeds must be non-negative m/s values (0 = static), got {speeds}")
    if p.method == "fe" and any(v == 0.0 for v in speeds):
        raise InputError("method=fe needs positive speeds; a static indentation curve: static=true")
    if not 3 <= p.depth_points <= 2000:
        raise InputError(f"depth_points must be in [3, 2000], got {p.depth_points}")
    static_pressures = p.static_pressures_Pa
    if static_pressures is not None and (not static_pressures or any(not (q > 0.0 and math.isfinite(q))
                                                                      for q in static_pressures)):
        raise InputError(f"pressures must be positive Pa values, got {static_pressures}")
    if poisson is None or not (-1.0 < poisson <= 0.5):
        raise InputError(f"poisson must be in (-1, 0.5], got {poisson}")
    if height is not None and not height > 0.0:
        raise InputError(f"block_height must be > 0 m, got {height}")
    if height is not None and math.isinf(height):
        height = None  # an infinitely high block is a half-space
    if tolerance is None or not (0.0 < tolerance < 1.0):
        raise InputError(f"tolerance must be in (0, 1), got {tolerance}")
    if p.resolution is not None and p.resolution < 16:
        raise InputError(f"resolution must be at least 16 points, got {p.resolution}")

    _check_series(p.series, notes)
    block = ViscoelasticBlock(p.material, poisson=poisson, height_m=height)
    _check_modulus(p.material, p.terms, speeds, notes)
    if p.yeoh is None:
        _check_small_strain(p.material, p.terms, speeds, pressure, notes)
    if p.static and p.sliding is not None:
        return _static_on_sliding(p, block, speeds, t0)
    if p.method == "fe":
        return _solve_fe(p, block, speeds, notes, t0)
    return _solve_spectral(p, block, speeds, notes, t0)


def _scale_groups(p: HysteresisProblem) -> list:
    """The profiles the spectral method solves: each scale alone (scales=separate) or all in one."""
    from labfric.contact.substrates import SumProfile

    if p.scales == "separate" and len(p.terms) > 1:
        return list(p.terms)
    return [p.terms[0] if len(p.terms) == 1 else SumProfile(tuple(p.terms))]


def _static_on_sliding(p: HysteresisProblem, block, speeds, t0: float) -> HysteresisSolution:
    """``static=true`` on an upstream result of the same problem: its sliding curve as it is, plus the
    static curve at its resolution, which is what solving the ladder again would give (the static
    curve only takes the ladder's final resolution from it). InputError when the upstream result
    is of another problem, so that a static curve is never attached to someone else's sliding one."""
    from labfric.measurement import jsonable

    up = p.sliding
    groups = _scale_groups(p)
    height = p.block_height_m if p.block_height_m is not None and math.isfinite(p.block_height_m) else None
    mine = {"method": p.method, "material": _material_keys(p, block), "pressure_Pa": float(p.pressure_Pa),
            "poisson": float(block.poisson), "block_height_m": None if height is None else float(height),
            "substrate_scales": [g.describe() for g in groups], "scales": p.scales, "tolerance": p.tolerance,
            "speeds_m_s": [float(v) for v in speeds], "temperature": p.temperature}
    differ = [k for k, v in mine.items() if jsonable(v) != jsonable(up.get(k))]
    if differ:
        raise InputError("static=true with an upstream hysteresis result: it is of another problem (differs in "
                         f"{', '.join(differ)}); name the step of the same material, substrate and conditions, "
                         "or leave results.hysteresis out to solve the sliding curve here")
    resolution = up["resolution"]
    n = int(p.resolution or (max(resolution) if isinstance(resolution, list) else resolution))
    data = copy.deepcopy(up)
    data["static_indentation"] = _static_curve(groups, block, n, p.static_pressures_Pa, p.pressure_Pa)
    data["sliding_from_upstream"] = True  # its report draws only the static curve (the sliding one is upstream's)
    data["notes"] = list(up.get("notes", [])) + [
        "the sliding curve is the upstream hysteresis result's (the same material, substrate, pressure and "
        "block); this step computed only the static indentation curve, and its section draws only that curve: "
        "the sliding figures are in the upstream step's section"]
    data["wall_time_s"] = time.perf_counter() - t0
    return HysteresisSolution(data, [], [])


def _check_series(series, notes: list[str]) -> None:
    """A Prony series in the ABAQUS convention: G0 > 0, relaxation times > 0, g_i >= 0, g_inf >= 0
    and g_inf + sum g_i = 1 (G0 is the instantaneous modulus). A sum above 1 is a negative
    long-time modulus in disguise; a negative tau has no meaning."""
    if series is None:
        return
    tau = np.asarray(series.tau, dtype=float)
    g = np.asarray(series.g, dtype=float)
    if not (math.isfinite(series.G0) and series.G0 > 0.0):
        raise InputError(f"the Prony series needs G0 > 0 Pa, got {series.G0}")
    if tau.size and not np.all(np.isfinite(tau) & (tau > 0.0)):
        bad = tau[~(np.isfinite(tau) & (tau > 0.0))][0]
        raise InputError(f"the Prony series has a relaxation time tau = {bad:g} s: every tau_i must be > 0 s")
    if not (np.all(np.isfinite(g) & (g >= 0.0)) and math.isfinite(series.g_inf) and series.g_inf >= 0.0):
        raise InputError("the Prony series needs g_i >= 0 and g_inf >= 0 (ABAQUS convention)")
    total = float(g.sum()) + float(series.g_inf)
    if total > 1.0 + 1e-6:
        raise InputError(f"the Prony series' g_i + g_inf = {total:.6g} > 1: in the ABAQUS convention they sum to 1 "
                         "(g_inf = 1 - sum g_i, G0 the instantaneous modulus)")
    if total < 1.0 - 1e-3:
        notes.append(_warn(f"the Prony series' g_i + g_inf = {total:.6g} do not sum to 1: G0 = {series.G0:.4g} Pa is "
                     f"then not the instantaneous modulus (that is G0 (g_inf + sum g_i) = {series.G0 * total:.4g} Pa)"))


def _check_small_strain(material, terms, speeds, pressure: float, notes: list[str]) -> None:
    """The linear solvers assume small strains; the nominal strain is about p / (3 |G*|) at the
    softest excitation (the relaxed modulus at v = 0)."""
    omega = np.array([2.0 * math.pi * v / t.period_m for t in terms for v in speeds])
    G = float(np.min(np.abs(np.asarray(material.complex(omega)))))
    strain = pressure / (3.0 * G) if G > 0 else math.inf
    if strain > SMALL_STRAIN_LIMIT:
        notes.append(_warn(f"the pressure {pressure:.3g} Pa is {pressure / G:.3g} times the softest shear modulus |G*| = "
                     f"{G:.3g} Pa: nominal strains of about {strain:.3g}, far beyond the small-strain assumption of "
                     "the linear solution (check G0 of the material, or use method=fe with finite_strain=true)"))


def _check_modulus(material, terms, speeds, notes: list[str]) -> None:
    """A rubber's shear modulus stays below a few GPa even when glassy; a Prony series that goes
    far beyond it at the excitation frequencies f = v/lambda is not a rubber (e.g. Table 18's
    L-CB40, whose g_inf of 1e-9 makes G0 = 2 C10/g_inf about 1e15 Pa)."""
    omega = np.array([2.0 * math.pi * v / t.period_m for t in terms for v in speeds])
    G = np.abs(np.asarray(material.complex(omega)))
    if G.max() > 1e10:
        notes.append(_warn(f"the material's |G*| reaches {G.max():.3g} Pa at the excitation frequencies f = v/lambda, "
                     "far above any rubber's glassy modulus (a few GPa): check G0 and g_inf of the Prony series"))


def _indentation_keys(states) -> dict:
    """The indentation lists of the result, the same for the spectral and the FE states."""
    return {"indentation_m": [s.indentation_mean_m for s in states],
            "indentation_cycle_amplitude_m": [s.indentation_amplitude_m for s in states],
            "indentation_cavity_centre_m": [s.indentation_cavity_m for s in states],
            "indentation_max_m": [s.indentation_max_m for s in states]}


def _material_keys(p: HysteresisProblem, block) -> dict:
    return {**{k: v for k, v in p.material_info.items() if k != "reference_temperature_C"},
            "G0_Pa": p.series.G0, "g_inf": p.series.g_inf, "n_terms": len(p.series.g),
            "G_relaxed_Pa": float(block.relaxed_shear_modulus)}


def _warnings(notes: list[str]) -> list[str]:
    return [str(n) for n in notes if (n.level == "warning" if isinstance(n, Note) else
                                      any(w in n for w in _UNTAGGED_WARNINGS))]


def _solve_spectral(p: HysteresisProblem, block, speeds, notes: list[str], t0: float) -> HysteresisSolution:
    from labfric.contact.spectral import solve_curve

    pressure, tolerance, height = p.pressure_Pa, p.tolerance, block.height_m
    for t in p.terms:
        notes.extend(t.notes)
    groups = _scale_groups(p)
    if len(groups) > 1:
        notes.append("scales computed separately at the nominal pressure and mu summed (thesis 4.3.2); "
                     "contact area = product of the scales' fractions, indentation from the largest scale")
    def scale_progress(k: int):
        if p.progress is None:
            return None
        return (lambda message: p.progress(f"scale {k + 1} of {len(groups)}: {message}")) if len(groups) > 1 \
            else p.progress

    # one pool for the ladders and the dissipation profiles (a pool costs about 60 ms to make and end)
    pool = None
    if p.workers and p.workers > 1 and len(speeds) * len(groups) > 1:
        from labfric.processes import worker_pool

        pool = worker_pool(min(int(p.workers), len(speeds) * len(groups)))
    try:
        curves = [solve_curve(g, block, pressure, speeds, tolerance=tolerance, resolution=p.resolution,
                              workers=min(int(p.workers), len(speeds)) if pool is not None else 1,
                              progress=scale_progress(k), pool=pool if len(speeds) > 1 else None)
                  for k, g in enumerate(groups)]
        return _spectral_result(p, block, speeds, notes, t0, groups, curves, pool)
    finally:
        if pool is not None:
            pool.shutdown()


def _spectral_result(p: HysteresisProblem, block, speeds, notes: list[str], t0: float, groups, curves,
                     pool) -> HysteresisSolution:
    """The result keys of the spectral method from its curves (one per scale solved)."""
    from labfric.contact.spectral import UNRESOLVED_LOAD_LIMIT, on_grid

    pressure, tolerance, height = p.pressure_Pa, p.tolerance, block.height_m
    largest = int(np.argmax([g.period_m for g in groups]))
    main = curves[largest]

    n_speeds = len(speeds)
    mu = [sum(c.states[i].mu for c in curves) for i in range(n_speeds)]
    mu_energy = [sum(c.states[i].mu_energy for c in curves) for i in range(n_speeds)]
    area = [float(np.prod([c.states[i].contact_fraction for c in curves])) for i in range(n_speeds)]
    err_per_speed = [sum(c.error_estimate[i] * abs(c.states[i].mu) for c in curves) / max(abs(mu[i]), 1e-300)
                     for i in range(n_speeds)]
    area_err = [max(c.area_error_estimate[i] for c in curves) for i in range(n_speeds)]
    balance = [abs(a - b) / max(abs(a), 1e-300) for a, b in zip(mu, mu_energy)]
    converged = all(c.converged for c in curves)
    if not converged:  # first: a number outside its tolerance must not be read without this
        notes.insert(0, _warn(f"the resolution ladder stopped before reaching the tolerance {tolerance:g} "
                        f"(error estimates: mu {max(err_per_speed):.2g}, contact area {max(area_err):.2g})"))
    stuck = [v for c in curves for v, s in zip(speeds, c.states) if not s.iteration_converged]
    if stuck:
        notes.append(_warn(f"the contact iteration stopped at its iteration limit for v = "
                     f"{', '.join(f'{v:g}' for v in sorted(set(stuck)))} m/s"))
    # On a rough profile some spots always just touch (a patch of one or two grid points); what
    # makes the result unreliable is load on unresolved patches.
    unresolved = max(s.unresolved_load_fraction for c in curves for s in c.states)
    if unresolved > UNRESOLVED_LOAD_LIMIT:
        narrowest = min(s.narrowest_contact_nodes for c in curves for s in c.states)
        notes.append(_warn(f"{100 * unresolved:.0f} % of the load sits on contact patches narrower than 5 grid points "
                     f"(the narrowest: {narrowest}): the contact is not resolved and mu, contact area and "
                     "pressure are unreliable (raise resolution, or check the material)"))
    if max(area_err) > tolerance:
        worst = int(np.argmax(area_err))  # a speed the ladder stopped early may hold the largest
        notes.append(_warn(f"the contact-area fraction is less accurate than mu: estimated relative error "
                     f"{max(area_err):.2g} at {speeds[worst]:g} m/s, {curves[0].states[worst].x_m.size} points "
                     "(raise resolution for more)"))
    # each speed at its own final resolution (the ladder stops a speed when its estimate is met)
    slopes_in_contact = [float(np.abs(g.sample(c.states[i].x_m.size)[2][c.states[i].pressure_Pa > 0]).max(initial=0.0))
                         for g, c in zip(groups, curves) for i in range(n_speeds)]
    if max(slopes_in_contact) > 0.5:
        notes.append(_warn(f"slopes up to {max(slopes_in_contact):.2f} in the contact: beyond the small-slope "
                     "(small-strain) assumption of the linear method; the FE method would be more accurate"))

    # the tables and profiles put the speeds side by side: a speed the ladder stopped earlier is
    # shown on the finest grid (interpolated; its numbers are its own rung's)
    states = [on_grid(s, groups[largest], main.resolution) for s in main.states]
    data = {
        "speeds_m_s": [float(v) for v in speeds],
        "mu_hys": mu,
        "contact_area_fraction": area,
        **_indentation_keys(states),
        "mu_hys_energy": mu_energy,
        "energy_balance_error": max(balance),
        "method": p.method,
        "method_reason": p.method_reason,
        "wall_time_s": 0.0,
        "resolution": main.resolution if len(curves) == 1 else [c.resolution for c in curves],
        "resolution_per_speed": main.resolutions if len(curves) == 1 else [c.resolutions for c in curves],
        "error_estimate": max(err_per_speed),
        "error_estimate_per_speed": err_per_speed,
        "error_estimate_method": ("max(|mu_N - mu_N/2|, |mu_N/2 - mu_N/4|) / |mu_N|, N surface points per period; "
                                  "a speed whose last four rungs converge geometrically (one sign, ratios 2-16 "
                                  "agreeing within 1.5x) on a resolved contact: the Richardson tail |mu_N - mu_N/2| / (r - 1), at least "
                                  "the gap to mu from the dissipated power and a tenth of the tolerance "
                                  "(error_estimate_kind_per_speed: rungs or richardson)"),
        "error_estimate_kind_per_speed": main.estimate_kind if len(curves) == 1 else [c.estimate_kind for c in curves],
        "contact_area_error_estimate": max(area_err),
        "tolerance": tolerance,
        "converged": converged,
        "resolution_ladder": [c.ladder for c in curves] if len(curves) > 1 else main.ladder,
        "pressure_Pa": float(pressure),
        "poisson": float(block.poisson),
        "block_height_m": None if height is None else float(height),
        "block_length_m": None,
        "substrate": p.substrate,
        "substrate_scales": [g.describe() for g in groups],
        "period_m": [float(g.period_m) for g in groups] if len(groups) > 1 else float(groups[0].period_m),
        "scales": p.scales,
        "material": _material_keys(p, block),
        "temperature": p.temperature,
        "solver": {"contraction": [s.contraction for s in states],
                   "outer_iterations": [s.outer_iterations for s in states],
                   "inner_iterations": [s.inner_iterations for s in states],
                   "complementarity_residual": max(s.complementarity for c in curves for s in c.states),
                   "full_contact": [s.full_contact for s in states]},
        "pressure_profiles": _profiles(states, PROFILE_POINTS_IN_RESULT),
        "notes": notes,
    }
    if len(curves) > 1:
        data["mu_hys_per_scale"] = [{"scale": g.describe(), "mu_hys": c.mu} for g, c in zip(groups, curves)]
    data["dissipation_profile"] = _spectral_dissipation_profiles(groups, curves, block, speeds, p.depth_points,
                                                                 pool=pool)
    data["dissipation_profile_method"] = (
        "spectral: q(y) = sum_n 2 omega_n Im(s_n : conj e_n), the x-mean loss of each surface harmonic's "
        "plane-strain field (Airy stress function, bonded back), summed over the scales; fit: least squares "
        "on ln q against y over the depths where q >= 1e-4 max q")
    if p.static:
        data["static_indentation"] = _static_curve(groups, block, int(p.resolution or max(c.resolution for c in curves)),
                                                   p.static_pressures_Pa, pressure)
    data["wall_time_s"] = time.perf_counter() - t0
    return HysteresisSolution(data, states, _warnings(notes))


def _solve_fe(p: HysteresisProblem, block, speeds, notes: list[str], t0: float) -> HysteresisSolution:
    """The FE method. On a periodic block at small strain without a given ``resolution``: the
    steady FE in the substrate's frame on meshes graded towards the contact
    (``labfric.contact.fe_steady``), each speed up its own ladder (``fe_curve.solve_fe_steady_ladder``).
    Otherwise the time-domain FE (``labfric.contact.fe``, or ``labfric.contact.fe_finite`` with a
    ``yeoh`` model): every speed at the resolution (``resolution`` = P2 elements per substrate
    period, 4 time steps per element width so that the substrate moves half a node spacing per
    step) and at half of it for the error estimate. The finite-strain contact Newton needs about
    32 elements per period on a steep profile (the multi-indenter), so its coarse rung is never
    below 32 unless the fine one is (48 elements: 32; its estimate is then conservative).
    A ladder (no ``resolution`` given) that ends above the tolerance refuses (InputError)."""
    from labfric.contact.fe_common import prony_for_time_domain
    from labfric.contact.substrates import SumProfile

    if block.height_m is None:
        raise InputError("method=fe needs a finite block_height (m)")
    length = p.block_length_m
    if length is not None and not length > 0.0:
        raise InputError(f"block_length must be > 0 m, got {length}")
    try:
        prony_for_time_domain(block.material)
    except ValueError as exc:
        raise InputError(f"method=fe: {exc}") from None
    profile = p.terms[0] if len(p.terms) == 1 else SumProfile(tuple(p.terms))
    if p.scales == "separate" and len(p.terms) > 1:
        notes.append("scales=separate is not used by method=fe: the scales are combined in one profile")
    for t in p.terms:
        notes.extend(t.notes)
    run = _run_fe(p, block, profile, speeds, notes)
    curve = run["curve"]
    estimate = curve.error_estimate
    if run["ladder"] and max(estimate) > p.tolerance:
        raise InputError(_fe_refusal(run, speeds, p.tolerance))
    if max(estimate) > p.tolerance:
        # first: a number outside its tolerance must not be read without this
        worst = speeds[int(np.argmax(estimate))]
        elements = run["resolution"].elements_per_period
        narrowest = min(st.contact_fraction for st in curve.states) * elements
        notes.insert(0, _warn(f"the FE error estimate {max(estimate):.2g} (against the coarser rung, worst at v = "
                              f"{worst:g} m/s) exceeds the tolerance {p.tolerance:g} at {elements} elements per period: "
                              "mu is not known to the tolerance"
                              + (f"; the contact is only about {narrowest:.1f} elements wide" if narrowest < 8 else "")
                              + "; raise resolution, or leave it unset (the ladder), or use method=spectral"))
    _note_unsteady(curve, notes)
    data = _fe_data(p, block, profile, run, notes)
    if p.static:
        data["static_indentation"] = _fe_static(p, block, profile, run["static_resolution"])
    data["wall_time_s"] = time.perf_counter() - t0
    return HysteresisSolution(data, curve.states, _warnings(notes))


def _run_fe(p: HysteresisProblem, block, profile, speeds, notes: list[str]) -> dict:
    """The FE curve and how it was computed: {curve, scheme, ladder (bool), resolution (the
    result's description), static_resolution (an FEResolution for the static curve), coarse}."""
    from labfric.contact.fe_common import FEResolution
    from labfric.contact.fe_curve import solve_fe_curve, solve_fe_ladder, solve_fe_steady_ladder

    yeoh, length, tolerance = p.yeoh, p.block_length_m, p.tolerance
    steady_tol = min(1e-3, 0.1 * tolerance)
    try:
        if p.resolution is None and yeoh is None and length is None:
            curve = solve_fe_steady_ladder(profile, block, p.pressure_Pa, speeds, tolerance, workers=p.workers,
                                           progress=p.progress)
            top = max(r["elements_per_contact"] for s in curve.ladder for r in s["rungs"])
            return {"curve": curve, "scheme": "steady", "ladder": True, "coarse": None,
                    "resolution": {**curve.resolution.describe(), "elements_per_contact": top},
                    "static_resolution": FEResolution(64, 256)}
        use_ladder = p.resolution is None and yeoh is None
        elements = int(p.resolution or (48 if yeoh is not None else FE_LADDER_MAX))
        if elements < 8:
            raise InputError(f"resolution (FE elements per period) must be at least 8, got {elements}")
        if profile.period_m / profile.smallest_wavelength_m * 8 > elements:
            notes.append(_warn(f"{elements} elements per period resolve the finest scale "
                           f"({profile.smallest_wavelength_m:g} m) with fewer than 8 elements: raise resolution"))
        resolution, coarse = FEResolution(elements, 4 * elements), None
        if yeoh is not None:
            coarse_elements = max(elements // 2, min(32, elements - 8))
            coarse = FEResolution(coarse_elements, 4 * coarse_elements, 1.0 + 2.0 * (resolution.growth - 1.0))
        if use_ladder:
            curve = solve_fe_ladder(profile, block, p.pressure_Pa, speeds, tolerance, max_elements=FE_LADDER_MAX,
                                    block_length_m=length, workers=p.workers, steady_tol=steady_tol,
                                    progress=p.progress)
            resolution = curve.resolution
        else:
            curve = solve_fe_curve(profile, block, p.pressure_Pa, speeds, resolution, block_length_m=length,
                                   workers=p.workers, steady_tol=steady_tol, yeoh=yeoh, coarse_resolution=coarse)
    except ValueError as exc:
        raise InputError(f"method=fe: {exc}") from None
    except RuntimeError as exc:  # the finite-strain contact Newton (or the steady contact) gave up
        raise InputError(f"method=fe: {exc} (raise resolution: on a steep profile the contact "
                         "needs about 32 P2 elements per period or more)") from None
    return {"curve": curve, "scheme": "time", "ladder": use_ladder, "coarse": coarse, "resolution": resolution,
            "static_resolution": resolution}


def _fe_refusal(run: dict, speeds, tolerance: float) -> str:
    """The one-line refusal of a ladder that ended above the tolerance, with its numbers."""
    curve = run["curve"]
    estimate = curve.error_estimate
    i = int(np.argmax(estimate))
    if run["scheme"] == "steady":
        rung = curve.ladder[i]["rungs"][-1]
        where = (f"{rung['elements_per_contact']} elements across the contact estimate "
                 f"{rung['contact_width_estimate_m']:.3g} m (smallest element {rung['smallest_element_m']:.3g} m, "
                 f"{rung['elements']} elements), the top of the steady FE ladder")
    else:
        elements = curve.resolution.elements_per_period
        width = curve.states[i].contact_fraction
        where = (f"{elements} elements per period, the top of the time-domain FE ladder; the contact covers "
                 f"{width:.3g} of the period, about {width * elements:.1f} elements")
    return (f"method=fe cannot reach the tolerance {tolerance:g}: its error estimate is {estimate[i]:.2g} at "
            f"v = {speeds[i]:g} m/s with {where}; no mu is returned (raise tolerance, or use method=spectral, "
            "or give resolution= to accept the time-domain FE with a warning)")


def _note_unsteady(curve, notes: list[str]) -> None:
    """The speeds whose time-domain run found no periodic steady state, at which rung."""
    fine = sorted({s.speed_m_s for s in curve.states if not s.steady})
    coarse = sorted({s.speed_m_s for s in curve.coarse if not s.steady} - set(fine))
    if fine:
        notes.append(_warn("no periodic steady state within the simulated periods for v = "
                           + ", ".join(f"{v:g}" for v in fine) + " m/s (the last period is reported)"))
    if coarse:
        notes.append(_warn("no periodic steady state within the simulated periods at the coarser rung (the error "
                           "estimate's partner) for v = " + ", ".join(f"{v:g}" for v in coarse) + " m/s"))


def _fe_data(p: HysteresisProblem, block, profile, run: dict, notes: list[str]) -> dict:
    """The result keys of the FE method (CLI contract)."""
    curve, coarse, scheme = run["curve"], run["coarse"], run["scheme"]
    states, estimate, length = curve.states, curve.error_estimate, p.block_length_m
    resolution = run["resolution"]
    if scheme == "steady":
        estimate_method = ("max(tail, |mu_h - mu_energy_h| / |mu_h|): tail = the steady FE result's distance to the "
                           "limit of its ladder (twice the elements across the contact per rung): from three rungs "
                           "|d2| / (d1/d2 - 1) (Richardson with the measured order), from two |mu_h - mu_2h| / |mu_h|; "
                           "and against its own mu from the dissipation")
    elif coarse is None:
        estimate_method = ("|mu_h - mu_2h| / |mu_h|: the FE result against half the elements and time steps"
                           + (" (the rung before on the ladder)" if run["ladder"] else ""))
    else:
        estimate_method = (f"|mu_h - mu_H| / |mu_h|: the FE result against {coarse.elements_per_period} "
                           "elements per period and 4 time steps per element")
    solver = {"scheme": scheme, "periods": [s.periods for s in states], "steady": [s.steady for s in states],
              "steady_half_resolution": [s.steady for s in curve.coarse],
              "steady_change": [s.steady_change for s in states], "dofs": states[0].n_dofs,
              "time_steps": [s.steps for s in states], "mu_hys_half_resolution": [s.mu for s in curve.coarse]}
    if coarse is not None:
        solver.update({"coarse_resolution": coarse.describe(),
                       "contact_tensile_max": [float(getattr(s, "contact_tensile_max", 0.0)) for s in states]})
    data = {
        "speeds_m_s": [float(v) for v in curve.speeds_m_s], "mu_hys": [s.mu for s in states],
        "contact_area_fraction": [s.contact_fraction for s in states], **_indentation_keys(states),
        "mu_hys_energy": [s.mu_energy for s in states],
        "energy_balance_error": max(s.energy_balance for s in states),
        "method": p.method, "method_reason": p.method_reason + (
            "; scheme: the steady state in the substrate's frame on a mesh graded towards the contact (a periodic "
            "block at small strain, no resolution given: Q2/Q1, the Prony arms along the streamlines)"
            if scheme == "steady" else "; scheme: time stepping in the rubber's frame (P2/P1"
            + (", finite strain" if p.yeoh is not None else "") + ")"),
        "wall_time_s": 0.0,
        "resolution": resolution if isinstance(resolution, dict) else resolution.describe(),
        "error_estimate": max(estimate), "error_estimate_per_speed": list(estimate),
        **({"resolution_ladder": curve.ladder} if run["ladder"] else {}),
        "error_estimate_method": estimate_method,
        "strain": "finite" if p.yeoh is not None else "small",
        "tolerance": p.tolerance,
        "converged": max(estimate) <= p.tolerance and all(s.steady for s in states + list(curve.coarse)),
        "pressure_Pa": float(p.pressure_Pa), "poisson": float(block.poisson),
        "block_height_m": float(block.height_m), "block_length_m": None if length is None else float(length),
        "substrate": p.substrate, "substrate_scales": [profile.describe()], "period_m": float(profile.period_m),
        "scales": "combined", "material": _material_keys(p, block), "temperature": p.temperature,
        "solver": solver,
        "pressure_profiles": _profiles(states, PROFILE_POINTS_IN_RESULT, float(profile.period_m)),
        "notes": notes,
    }
    if p.hyperelastic_info is not None:
        data["hyperelastic"] = p.hyperelastic_info
    if length is not None:
        data["dissipation_split"] = [s.dissipation_split for s in states]
    data["dissipation_profile"] = [_profile_entry(s.speed_m_s, s.dissipation_profile["depth_m"],
                                                  s.dissipation_profile["q_W_m3"]) for s in states]
    data["dissipation_profile_method"] = (
        "fe: the energy dissipated in the Prony arms over the last period at each quadrature point, divided "
        "by the period, averaged over x in each mesh row (depth = row centre); fit: least squares on ln q "
        "against y over the rows where q >= 1e-4 max q" if scheme == "time" else
        "fe (steady): the Prony arms' dissipated power h_i : h_i / (2 eta_i) at each quadrature point, averaged "
        "over x in each mesh row (depth = row centre); fit: least squares on ln q against y over the rows where "
        "q >= 1e-4 max q")
    return data


def _fe_static(p: HysteresisProblem, block, profile, resolution) -> dict:
    """The relaxed static indentation curve of the FE method (``static=true``)."""
    from labfric.contact.fe import solve_fe_static

    pressures = [float(q) for q in (p.static_pressures_Pa or [p.pressure_Pa])]
    if p.yeoh is not None:
        from labfric.contact.fe_finite import solve_fe_finite_static

        try:
            static = solve_fe_finite_static(profile, block, pressures, resolution, block_length_m=p.block_length_m,
                                            yeoh=p.yeoh)
        except RuntimeError as exc:
            raise InputError(f"static, finite strain: {exc} (raise resolution)") from None
    else:
        static = solve_fe_static(profile, block, pressures, resolution, block_length_m=p.block_length_m)
    return {"pressures_Pa": pressures, "indentation_m": [s["indentation_m"] for s in static],
            "contact_area_fraction": [s["contact_area_fraction"] for s in static],
            "approach_m": [s["approach_m"] for s in static], "resolution": resolution.describe(),
            "modulus": ("the relaxed Yeoh energy at finite strain (the long-time limit of a hold)" if p.yeoh is not None
                        else "relaxed (long-time) shear modulus G_inf = G0 g_inf, elastic contact"),
            "G_relaxed_Pa": float(block.relaxed_shear_modulus),
            "indentation_definition": "mean depth of the rubber surface below the plane of the asperity tips"}


def _profile_entry(speed: float, depths, q) -> dict:
    from labfric.contact.spectral import exponential_fit

    Q0, a, r2 = exponential_fit(depths, q)
    return {"speed_m_s": float(speed), "depth_m": [float(y) for y in depths], "q_W_m3": [float(v) for v in q],
            "Q0_W_m3": Q0, "a_1_m": a, "r_squared": r2}


def _spectral_dissipation_profiles(groups, curves, block, speeds, depth_points: int, pool=None) -> list[dict]:
    """Per speed, the x-mean dissipation density q(y) (W/m^3) against the depth below the surface,
    from the harmonic solution (``contact.spectral.dissipation_profile``), summed over the scales
    when they are computed separately, and its exponential fit. The depths are log-spaced from
    1/1000 of the largest period to the block height (2 periods for a half-space), at
    ``depth_points`` over that span, and continued at the same density up from a tenth of the
    finest grid cell where that lies shallower: a measured profile's finest scales dissipate within
    microns (on the demo's granite band below 15.2 mm, 77 % of the power lay above period/1000 =
    0.1 mm, where the heat build-up could only place it at half that depth). With ``pool`` (the
    ladder's, open when the step has workers) the states are shared out over it (each is
    independent: on the demo's granite, four states of up to 65536 points, 0.35 s of CPU that
    would otherwise follow the ladder one after the other)."""
    from labfric.contact.spectral import default_depths, dissipation_profile

    period = max(float(g.period_m) for g in groups)
    depths = default_depths(period, block.height_m, int(depth_points or 50))
    cell = min(float(g.period_m) / len(c.states[i].x_m) for g, c in zip(groups, curves) for i in range(len(speeds)))
    if cell / 10.0 < depths[0]:
        density = (len(depths) - 1) / math.log10(depths[-1] / depths[0])   # points per decade
        extra = int(math.ceil(density * math.log10(depths[0] / (cell / 10.0))))
        depths = np.concatenate([np.logspace(math.log10(cell / 10.0), math.log10(depths[0]), extra + 1)[:-1], depths])
    states = [c.states[i] for i in range(len(speeds)) for c in curves]
    if pool is not None and len(states) > 1:
        qs = list(pool.map(dissipation_profile, states, [block] * len(states), [depths] * len(states)))
    else:
        qs = [dissipation_profile(s, block, depths) for s in states]
    out = []
    for i, v in enumerate(speeds):
        q = sum(qs[i * len(curves) + j] for j in range(len(curves)))
        out.append(_profile_entry(v, depths, q))
    return out


def _static_curve(groups, block, n: int, static_pressures, pressure) -> dict:
    """The static indentation curve (load only): the elastic contact of the block with the relaxed
    (long-time) modulus G_inf = G0 g_inf, i.e. the steady state at zero speed (every harmonic sees
    omega = 0), at each pressure of ``pressures`` (default the nominal pressure), on the combined
    profile. It is the end state of an infinitely long hold; a hold of t_hold that is short against
    the longest relaxation time would be stiffer (G(t_hold) > G_inf). Resolution: ``resolution`` or
    the sliding curve's (``n``), with N/2 and N/4 for the error estimates (as ``error_estimates``)."""
    from labfric.contact.spectral import error_estimates, solve_steady_contact
    from labfric.contact.substrates import SumProfile

    profile = groups[0] if len(groups) == 1 else SumProfile(tuple(groups))
    pressures = [float(q) for q in (static_pressures or [pressure])]
    rungs = [[solve_steady_contact(profile, block, p, 0.0, m, tol=1e-9) for p in pressures]
             for m in (max(16, n // 4), max(16, n // 2), n)]
    states = rungs[-1]
    return {"pressures_Pa": pressures, "indentation_m": [s.indentation_mean_m for s in states],
            "contact_area_fraction": [s.contact_fraction for s in states],
            "approach_m": [s.approach_m for s in states],
            "indentation_error_estimate": error_estimates(*rungs[::-1], quantity="indentation_mean_m"),
            "contact_area_error_estimate": error_estimates(*rungs[::-1], quantity="contact_fraction"),
            "resolution": n,
            "modulus": "relaxed (long-time) shear modulus G_inf = G0 g_inf, elastic contact",
            "G_relaxed_Pa": float(block.relaxed_shear_modulus),
            "indentation_definition": "mean depth of the rubber surface below the plane of the asperity tips"}


def _profiles(states, points: int, period: float | None = None) -> dict:
    """The pressure and rubber surface at the lowest, middle and highest speed (every speed is in
    the ``contact_pressure`` table), x measured from the highest tip (so a contact is not cut by
    the period's ends): over one period at <= ``points`` points, and in ``contact`` the window
    around the loaded nodes at <= ``points`` points (contacts are narrow)."""
    states = [states[i] for i in sorted({0, len(states) // 2, len(states) - 1})]
    if period is not None and not _uniform_from_zero(states[0].x_m, period):
        states = [_resampled(s, period) for s in states]
    n = states[0].x_m.size
    period = states[0].x_m[1] * n
    shift = n // 2 - int(np.argmax(states[0].z_m))
    x = (np.arange(n) - n // 2) * (period / n)
    z = np.roll(states[0].z_m, shift)
    pressures = [np.roll(s.pressure_Pa, shift) for s in states]
    surfaces = [np.roll(s.surface_m, shift) for s in states]
    stride = max(1, n // points)
    full = slice(0, n, stride)
    loaded = np.nonzero(np.any(np.array(pressures) > 0.0, axis=0))[0]
    lo, hi = int(loaded.min()), int(loaded.max())
    margin = max(2, (hi - lo) // 5)
    lo, hi = max(0, lo - margin), min(n - 1, hi + margin)
    zoom = slice(lo, hi + 1, max(1, (hi - lo + 1) // points))
    return {"x_from_tip_m": x[full].tolist(), "substrate_z_m": z[full].tolist(),
            "speeds_m_s": [s.speed_m_s for s in states],
            "pressure_Pa": [q[full].tolist() for q in pressures],
            "surface_z_m": [q[full].tolist() for q in surfaces],
            "contact": {"x_from_tip_m": x[zoom].tolist(), "substrate_z_m": z[zoom].tolist(),
                        "pressure_Pa": [q[zoom].tolist() for q in pressures]}}


def _uniform_from_zero(x: np.ndarray, period: float) -> bool:
    n = x.size
    return n > 1 and abs(x[0]) < 1e-12 * period and np.allclose(np.diff(x), period / n, rtol=1e-9)


def _resampled(state, period: float, points: int = 4096):
    """A state on a graded face (the steady FE) on a uniform grid of ``points`` from x = 0, for the
    profiles of the result: heights and surface linearly interpolated, the pressure too (zero
    outside the loaded nodes)."""
    from types import SimpleNamespace

    order = np.argsort(np.mod(state.x_m, period))
    x = np.mod(state.x_m, period)[order]
    grid = np.arange(points) * (period / points)

    def on_grid(values):
        v = np.asarray(values)[order]
        return np.interp(grid, np.r_[x[-1] - period, x, x[0] + period], np.r_[v[-1], v, v[0]])

    return SimpleNamespace(x_m=grid, z_m=on_grid(state.z_m), pressure_Pa=np.maximum(on_grid(state.pressure_Pa), 0.0),
                           surface_m=on_grid(state.surface_m), speed_m_s=state.speed_m_s)
