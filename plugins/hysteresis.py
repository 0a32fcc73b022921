"""``hysteresis``: the hysteresis friction coefficient mu_hys(v) of a rubber block sliding over a
rigid substrate without friction, so that all resistance is viscoelastic loss (thesis 4.3,
physics.md section 5).

Methods (parameter ``method``):
- ``spectral``: the steady-state periodic method of ``labfric.contact.spectral`` (plane strain,
  linear viscoelastic Prony series in shear with an elastic bulk modulus, an infinitely long block
  of height ``block_height`` bonded to a rigid back, a periodic substrate). Fast: an mu(v) curve in
  about a second.
- ``fe``: the time-domain finite-element method of ``labfric.contact.fe`` (plane strain, small
  strain, mixed P2/P1 u-p elements, the Prony arms' recursive update, frictionless unilateral
  contact; a periodic block or a finite one of ``block_length`` with its leading / middle /
  trailing split of the dissipation). ``resolution`` = P2 elements per substrate period
  (default 64; 4 time steps per element width); the error estimate compares with half of it.
  Seconds to a minute per speed.
- ``auto`` (default): ``spectral`` when its assumptions hold (periodic substrate, infinite block,
  linear viscoelasticity), otherwise ``fe``; ``method_reason`` says why.

Several length scales (parameter ``scales``): ``combined`` (default) solves the summed profile in
one contact problem; ``separate`` is the thesis' superposition (section 4.3.2): each scale is
solved alone on a flat-topped copy of itself at the full nominal pressure and the mu are added.
That assumes the scales do not interact: the fine scale is excited at v / lambda_fine everywhere
(not only inside the coarse scale's contact patches, where it would see a higher local pressure
over a smaller area), and the coarse deformation is not changed by the fine roughness. It is the
cheaper and the thesis' way; ``combined`` is the one without that assumption.

Material: parameter ``material`` = ``table18:H-CB40`` (thesis Table 18 with G0 = 2 C10/g_inf), a
path to a ``prony`` result JSON, or nothing: then the ``prony`` result of the scene. Temperature:
with a ``mastering`` result, its WLF (and Arrhenius vertical shifts, when it has activation
energies) moves the series from its reference temperature to ``temperature``; a Table 18 material
without a mastering result uses the thesis' Table 8 WLF constants (T_ref = 20 degC, horizontal shift
only); otherwise the series is used at its own reference temperature and the result says so.

Result keys (CLI contract): ``speeds_m_s``, ``mu_hys``, ``contact_area_fraction``, ``indentation_m``
(lists of equal length), ``method``, ``wall_time_s``; also ``method_reason``, ``resolution``,
``error_estimate`` (max over speeds of max(|mu_N - mu_N/2|, |mu_N/2 - mu_N/4|)/|mu_N|, N the
resolution) with ``error_estimate_per_speed``,
``mu_hys_energy`` (the same mu from the dissipated power) and ``energy_balance_error``,
``indentation_cycle_amplitude_m``, ``indentation_cavity_centre_m``, ``pressure_profiles``,
``dissipation_profile`` and, with ``static=true``, ``static_indentation``.

``dissipation_profile`` (input to the heat build-up, physics.md section 8): per speed
{``speed_m_s``, ``depth_m``, ``q_W_m3``, ``Q0_W_m3``, ``a_1_m``, ``r_squared``}, the time-averaged
dissipated power per unit volume q(y) averaged over x (= over a material point's cycle) against
the depth y below the rubber surface, and the fit q ~ Q0 exp(-a y) (least squares on ln q, as a
spreadsheet's exponential trend line, over the depths where q >= 1e-4 max q; R^2 on ln q).
Spectral: evaluated from the harmonic solution at ``depth_points`` log-spaced depths
(``contact.spectral.dissipation_profile``; its depth integral is the dissipated power
mu_energy p0 v); FE: the Prony arms' dissipation of the last period averaged over each mesh row.
Also the table ``dissipation_profile`` and a figure.

``static_indentation`` (``static=true``; load only, "the same machinery with zero speed"):
{``pressures_Pa``, ``indentation_m``, ``contact_area_fraction``, ``approach_m``, ...} at the pressures
of ``pressures`` (default ``pressure``): the elastic contact with the relaxed (long-time) modulus
G_inf = G0 g_inf, i.e. the end state of an infinitely long hold (not G(t_hold)). A speed of 0 in
``speeds`` gives the same state in the sliding lists (spectral method).

``indentation_m`` is the mean depth of a rubber material point below the plane of the asperity
tips over one cycle (period lambda/v) - the thesis' "average of the sinusoidal cycles" of the
tracked point A (section 4.4.3), positive into the cavities; ``indentation_cycle_amplitude_m`` is
half its peak-to-peak swing; ``indentation_cavity_centre_m`` the depth over the lowest point of
the substrate (what a sensor looking through a pinhole in the cavity centre sees in the steady
state).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from labfric import hookimpl
from labfric.analysis import Analysis, Parameter, ReportSection, Result
from labfric.errors import InputError

VERSION = "3"
DEFAULT_SPEEDS_M_S = [float(v) for v in np.logspace(-4.0, 0.0, 13)]
PROFILE_POINTS_IN_RESULT = 256

PARAMETERS = (
    Parameter("material", None, "", "Prony series: 'table18:H-CB40', a path to a prony result JSON; "
              "default: the scene's prony result", type="str"),
    Parameter("substrate", None, "", "profile: 'sine:wavelength=2e-3,amplitude=1e-3[,tip_radius=...]', "
              "'multi-indenter[:micro=1]', a profile file (x_m, z_m); scales joined by '+'",
              type="str", scene="substrate.profile"),
    Parameter("pressure", 0.26e6, "Pa", "nominal pressure", scene="conditions.pressure_Pa"),
    Parameter("speeds", DEFAULT_SPEEDS_M_S, "m/s", "sliding speeds, comma separated", type="floats",
              scene="conditions.speeds_m_s"),
    Parameter("temperature", None, "degC", "temperature (needs WLF: a mastering result or a Table 18 "
              "material); default: the series' reference temperature", scene="conditions.temperature_C"),
    Parameter("poisson", 0.5, "", "Poisson's ratio at the relaxed modulus (bulk modulus elastic); "
              "0.5 = incompressible, exact in the spectral method"),
    Parameter("block_height", 10e-3, "m", "height of the rubber block (bonded to a rigid back)"),
    Parameter("block_length", None, "m", "length of the block; absent = infinitely long (periodic)"),
    Parameter("method", "auto", "", "auto, spectral or fe", type="str", choices=("auto", "spectral", "fe")),
    Parameter("tolerance", 0.01, "", "relative error allowed on mu (resolution ladder)"),
    Parameter("resolution", None, "", "spectral: surface points per period (default: chosen by the ladder); "
              "fe: P2 elements per period (default 64)", type="int"),
    Parameter("workers", 1, "", "processes for the speeds (each speed is independent)", type="int"),
    Parameter("scales", "combined", "", "combined: all scales in one profile; separate: each scale alone "
              "at the nominal pressure and mu summed (the thesis' superposition, 4.3.2)", type="str",
              choices=("combined", "separate")),
    Parameter("static", False, "", "also compute the static indentation curve (load only, the relaxed "
              "modulus G_inf = G0 g_inf: the long-time limit of a hold) at the pressures of 'pressures'",
              type="bool"),
    Parameter("pressures", None, "Pa", "nominal pressures of the static indentation curve, comma separated "
              "(default: pressure)", type="floats"),
    Parameter("depth_points", 50, "", "depths of the dissipation profile (log-spaced from period/1000 to "
              "the block height)", type="int"),
    Parameter("finite_strain", False, "", "fe: large strain with the Yeoh relaxed response and the Prony series on "
              "its isochoric stress (labfric.contact.fe_finite); needs a Yeoh model: the hyperelastic result, "
              "or the hyperelastic parameter", type="bool"),
    Parameter("hyperelastic", None, "", "the Yeoh model for finite_strain: 'table10:H-CB40' or 'C10,C20,C30' in Pa; "
              "default: the scene's hyperelastic result, else thesis Table 10 for the material's name", type="str"),
    Parameter("interpolation", "auto", "", "between the samples of a measured profile: fourier (band-limited, "
              "the default for uniform sampling) or linear (segments, as a CAD import; non-uniform sampling)",
              type="str", choices=("auto", "fourier", "linear")),
    Parameter("band", None, "", "use this band (name or 1-based number) of the profile_scales result as "
              "the substrate", type="str"),
)


# ---------------------------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------------------------

def _yeoh(inputs, params, material_info: dict, series, notes: list) -> tuple[object, dict]:
    """(contact.fe_finite.Yeoh, description) for finite_strain: the ``hyperelastic`` parameter
    ('table10:NAME' or 'C10,C20,C30' in Pa), the scene's hyperelastic result (Yeoh or neo-Hooke),
    or thesis Table 10 for the material's Table 18 / scene name. The Yeoh energy is the relaxed
    response (G0 = 2 C10 / g_inf replaces the Prony series' own G0; its g_i, tau_i stay)."""
    from labfric.contact.fe_finite import Yeoh

    spec = params.get("hyperelastic")
    if spec:
        text = str(spec).strip()
        if text.lower().startswith("table10:"):
            name = text.split(":", 1)[1].strip()
            try:
                yeoh = Yeoh.from_table10(name)
            except ValueError as exc:
                raise InputError(f"hyperelastic={text!r}: {exc}") from None
            source = f"thesis Table 10 ({name})"
        else:
            try:
                values = [float(v) for v in text.split(",")]
            except ValueError:
                values = []
            if not 1 <= len(values) <= 3 or not values[0] > 0.0:
                raise InputError(f"hyperelastic={text!r}: expected 'table10:NAME' or 'C10[,C20[,C30]]' in Pa, C10 > 0")
            yeoh = Yeoh(*values)
            source = "hyperelastic parameter"
    elif "hyperelastic" in inputs.results:
        data = inputs.results["hyperelastic"].data
        model = str(data.get("model", "")).lower()
        if model not in ("yeoh", "neo_hooke"):
            raise InputError(f"finite_strain needs a Yeoh (or neo-Hooke) hyperelastic result, got model {model!r}; "
                             "refit with model=yeoh or give hyperelastic=C10,C20,C30")
        yeoh = Yeoh(float(data["C10_Pa"]), float(data.get("C20_Pa") or 0.0), float(data.get("C30_Pa") or 0.0))
        source = f"hyperelastic result ({model})"
    else:
        name = material_info.get("table18") or ((inputs.scene or {}).get("material") or {}).get("name")
        try:
            yeoh = Yeoh.from_table10(str(name)) if name else None
        except ValueError:
            yeoh = None
        if yeoh is None:
            raise InputError("finite_strain=true needs a Yeoh model: a hyperelastic step in the scene, or "
                             "hyperelastic=table10:H-CB40 or hyperelastic=C10,C20,C30 (Pa)")
        source = f"thesis Table 10 ({name})"
    relaxed_prony = float(series.G0) * float(series.g_inf)
    if abs(2.0 * yeoh.C10 / relaxed_prony - 1.0) > 0.1:
        notes.append(f"the Yeoh relaxed shear modulus 2 C10 = {2 * yeoh.C10:.4g} Pa differs from the Prony series' "
                     f"G0 g_inf = {relaxed_prony:.4g} Pa by more than 10 %: finite strain uses G0 = 2 C10 / g_inf")
    return yeoh, {"model": "yeoh", "source": source, "C10_Pa": yeoh.C10, "C20_Pa": yeoh.C20, "C30_Pa": yeoh.C30,
                  "G0_Pa": 2.0 * yeoh.C10 / float(series.g_inf)}


def _material(inputs, params) -> tuple[object, dict]:
    """(PronySeries, description) from the parameter, the prony result or the scene."""
    from labfric.models.viscoelastic import PronySeries

    spec = params.get("material")
    if spec:
        spec = str(spec).strip()
        name = spec.split(":", 1)[1].strip() if spec.lower().startswith("table18:") else spec
        path = Path(spec).expanduser()
        scene_dir = (inputs.scene or {}).get("scene_dir")
        if not path.is_absolute() and scene_dir and (Path(scene_dir) / path).is_file():
            path = Path(scene_dir) / path
        if path.suffix.lower() == ".json" or path.is_file():
            if not path.is_file():
                raise InputError("prony result file not found", path)
            try:
                data = json.loads(path.read_text(encoding="utf-8-sig"))
            except (OSError, ValueError) as exc:
                raise InputError(f"not a JSON prony result ({exc})", path) from None
            if isinstance(data, dict) and isinstance(data.get("results"), dict):  # a scene's results.json
                found = [r for step, r in data["results"].items()
                         if isinstance(r, dict) and ((r.get("_info") or {}).get("provides") or step) == "prony"]
                if not found:
                    raise InputError("the scene results hold no prony result", path)
                data = found[0]
            if not isinstance(data, dict):
                raise InputError("not a prony result (expected a JSON object)", path)
            return _prony_from_data(data, str(path)), {"source": f"prony result {path}",
                                                     "reference_temperature_C": data.get("reference_temperature_C")}
        try:
            series = PronySeries.from_table18(name)
        except KeyError as exc:
            raise InputError(f"material {spec!r}: {exc.args[0]}; or give a prony result JSON") from None
        return series, {"source": f"thesis Table 18 ({name}), G0 = 2 C10 / g_inf", "table18": name}
    if "prony" in inputs.results:
        data = inputs.results["prony"].data
        return _prony_from_data(data, "prony result"), {"source": "prony result",
                                                        "reference_temperature_C": data.get("reference_temperature_C")}
    scene_material = (inputs.scene or {}).get("material") or {}
    name = scene_material.get("prony") or scene_material.get("name")
    if name:
        try:
            return PronySeries.from_table18(str(name)), {
                "source": f"thesis Table 18 ({name}) from the scene's material name", "table18": str(name)}
        except KeyError:
            pass
    raise InputError("hysteresis needs a material: a prony result (scene step 'prony'), "
                     "material=table18:H-CB40 or material=PATH/TO/prony.json")


def _prony_from_data(data: dict, where: str):
    from labfric.models.viscoelastic import PronySeries

    try:
        series = PronySeries.from_dict(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{where}: expected a prony result with G0_Pa, g_inf and terms [{{g, tau_s}}] "
                         f"({type(exc).__name__}: {exc})") from None
    if not series.G0 > 0.0 or min(series.g, default=0.0) < 0.0 or series.g_inf < 0.0:
        raise InputError(f"{where}: the Prony series must have G0 > 0 and non-negative g_i, g_inf")
    return series


def _temperature_shift(series, description: dict, inputs, params, notes: list[str]):
    """(material for the solver, shift description)."""
    from labfric.contact.spectral import ShiftedModulus
    from labfric.models.viscoelastic import R_GAS, wlf_log10_aT, wlf_rereference

    T = params.get("temperature")
    mastering = inputs.results.get("mastering")
    if mastering is not None:
        m = mastering.data
        try:
            C1, C2 = float(m["wlf"]["C1"]), float(m["wlf"]["C2"])
            T_master = float(m["reference_temperature_C"])
        except (KeyError, TypeError, ValueError):
            raise InputError("mastering result: expected wlf {C1, C2} and reference_temperature_C") from None
        T_ref = description.get("reference_temperature_C")
        T_ref = T_master if T_ref is None else float(T_ref)
        if T_ref != T_master:
            C1, C2 = wlf_rereference(C1, C2, T_master, T_ref)
        source = "mastering result (WLF"
        energies = m.get("activation_energy_kJ_mol") or {}
    elif "table18" in description:
        from labfric.data import read_table

        table = read_table("wlf_table8.csv")
        row = table[table["compound"] == description["table18"]]
        if row.empty:
            if T is not None:
                notes.append(f"temperature {T} degC not applied: no WLF constants for {description['table18']}; "
                             "the Prony series is used at its own reference temperature")
            return series, {"temperature_C": None, "reference_temperature_C": None, "log10_aT": 0.0,
                            "source": "none (series at its own reference temperature)"}
        C1, C2, T_ref = (float(row[c].iloc[0]) for c in ("C1", "C2_degC", "Tref_degC"))
        source = "thesis Table 8 (WLF"
        energies = {}
    else:
        if T is not None:
            notes.append(f"temperature {T} degC not applied: no WLF shift available (give a mastering result); "
                         "the Prony series is used at its own reference temperature")
        return series, {"temperature_C": None, "reference_temperature_C": description.get("reference_temperature_C"),
                        "log10_aT": 0.0, "source": "none (series at its own reference temperature)"}
    if T is None:
        T = T_ref
    if C2 + (T - T_ref) <= 0.0:
        raise InputError(f"temperature {T} degC is below the WLF singularity T_ref - C2 = {T_ref - C2:.1f} degC")
    log10_aT = float(wlf_log10_aT(T, C1, C2, T_ref)) + 0.0  # no -0.0 in the result
    Tk, Trk = T + 273.15, T_ref + 273.15

    def bT(key):
        Ea = energies.get(key)
        return 1.0 if Ea in (None, 0.0) else math.exp(float(Ea) * 1e3 / R_GAS * (1.0 / Trk - 1.0 / Tk))

    bT_storage, bT_loss = bT("storage"), bT("loss")
    vertical = bT_storage != 1.0 or bT_loss != 1.0
    shift = {"temperature_C": float(T), "reference_temperature_C": float(T_ref), "log10_aT": log10_aT,
             "bT_storage": bT_storage, "bT_loss": bT_loss, "wlf": {"C1": C1, "C2": C2},
             "source": source + (" + Arrhenius vertical shifts)" if vertical else ", horizontal only)")}
    if log10_aT == 0.0 and not vertical:
        return series, shift
    return ShiftedModulus(series, log10_aT, bT_storage, bT_loss), shift


def _check_modulus(material, terms, speeds, notes: list[str]) -> None:
    """A rubber's shear modulus stays below a few GPa even when glassy; a Prony series that goes
    far beyond it at the excitation frequencies f = v/lambda is not a rubber (e.g. Table 18's
    L-CB40, whose g_inf of 1e-9 makes G0 = 2 C10/g_inf about 1e15 Pa)."""
    omega = np.array([2.0 * math.pi * v / t.period_m for t in terms for v in speeds])
    G = np.abs(np.asarray(material.complex(omega)))
    if G.max() > 1e10:
        notes.append(f"the material's |G*| reaches {G.max():.3g} Pa at the excitation frequencies f = v/lambda, "
                     "far above any rubber's glassy modulus (a few GPa): check G0 and g_inf of the Prony series")


def _substrate_terms(inputs, params):
    from labfric.contact.substrates import MeasuredProfile, parse_substrate_terms, profile_from_measurement

    band = params.get("band")
    if band:
        # one length-scale band of a measured profile, split by the profile_scales analysis
        scales = (inputs.results or {}).get("profile_scales")
        if scales is None or "bands" not in scales.tables:
            raise InputError(f"band={band!r} needs a profile_scales result (a profile_scales step in the scene)")
        t = scales.tables["bands"]
        names = [b["name"] for b in scales.data.get("bands", [])]
        key = names[int(band) - 1] if str(band).isdigit() and 1 <= int(band) <= len(names) else str(band)
        if f"z_{key}_m" not in t.columns:
            raise InputError(f"band={band!r}: no such band in the profile_scales result (bands: {', '.join(names)})")
        x = t["x_m"].to_numpy(float)
        return ([MeasuredProfile(x - x[0], t[f"z_{key}_m"].to_numpy(float), source=f"profile_scales band {key}")],
                f"profile_scales band {key}")
    profiles = inputs.of_kind("surface.profile")
    if profiles:
        if len(profiles) > 1:
            raise InputError(f"hysteresis takes one surface profile, got {len(profiles)}")
        return [profile_from_measurement(profiles[0])], f"measurement {profiles[0].label}"
    tables = [(name, t) for name, t in (inputs.tables or {}).items()
              if "x_m" in getattr(t, "columns", ()) and "z_m" in t.columns]
    if tables:
        name, t = tables[0]
        return [MeasuredProfile(t["x_m"].to_numpy(float), t["z_m"].to_numpy(float), source=name)], f"table {name}"
    spec = params.get("substrate")
    if not spec:
        raise InputError("hysteresis needs a substrate: substrate=sine:wavelength=2e-3,amplitude=1e-3, "
                         "substrate=multi-indenter, a profile file, or a surface.profile input")
    base = (inputs.scene or {}).get("scene_dir")
    return parse_substrate_terms(str(spec), base_dir=base), str(spec)


def _indentation_keys(states) -> dict:
    """The indentation lists of the result, the same for the spectral and the FE states."""
    return {"indentation_m": [s.indentation_mean_m for s in states],
            "indentation_cycle_amplitude_m": [s.indentation_amplitude_m for s in states],
            "indentation_cavity_centre_m": [s.indentation_cavity_m for s in states],
            "indentation_max_m": [s.indentation_max_m for s in states]}


def choose_method(params, terms) -> tuple[str, str]:
    """(method, reason); InputError when the requested method cannot handle the problem. ``auto``
    takes the spectral method when its assumptions hold (a periodic substrate, an infinitely long
    block) and the time-domain FE method otherwise."""
    method = params.get("method") or "auto"
    failures = []
    length = params.get("block_length")
    if length is not None:
        failures.append(f"the block has a finite length (block_length={length:g} m): its leading and trailing "
                        "edges (thesis 4.3.4) break the periodicity the spectral method relies on")
    aperiodic = [t.describe() for t in terms if not getattr(t, "periodic", True)]
    if aperiodic:
        failures.append(f"the substrate is not periodic ({', '.join(aperiodic)})")
    if params.get("finite_strain"):
        if method == "spectral":
            raise InputError("finite_strain=true needs method=fe (or auto): the spectral method is linear, small strain")
        return "fe", ("fe: finite strain requested; time-domain finite elements at large strain (total Lagrangian "
                      "P2/P1 mixed u-p, Yeoh relaxed energy with Prony internal variables on its isochoric stress, "
                      "frictionless node-to-surface contact by a semi-smooth Newton method)")
    if method == "fe":
        return "fe", ("fe: requested; time-domain finite elements (P2/P1 mixed u-p, Prony internal variables, "
                      "frictionless contact by an active-set constrained conjugate gradient)")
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


# ---------------------------------------------------------------------------------------------
# the analysis
# ---------------------------------------------------------------------------------------------

def run_hysteresis(inputs, params) -> Result:
    from labfric.contact.spectral import ViscoelasticBlock, solve_curve
    from labfric.contact.substrates import SumProfile

    t0 = time.perf_counter()
    notes: list[str] = []
    terms, substrate_text = _substrate_terms(inputs, params)
    interpolation = params.get("interpolation") or "auto"
    terms = [t.reinterpolated(interpolation) if hasattr(t, "reinterpolated") else t for t in terms]
    method, reason = choose_method(params, terms)
    series, material_info = _material(inputs, params)
    material, shift = _temperature_shift(series, material_info, inputs, params, notes)
    if shift["source"].startswith("none"):
        notes.append("the Prony series is taken at its own reference temperature")
    yeoh = yeoh_info = None
    if params.get("finite_strain"):
        yeoh, yeoh_info = _yeoh(inputs, params, material_info, series, notes)
    elif "hyperelastic" in inputs.results:
        notes.append("the hyperelastic result is not used: the small-strain methods are linear; the long-term "
                     "modulus comes from the Prony series (finite_strain=true uses it)")

    pressure = params.get("pressure")
    speeds = params.get("speeds") or []
    poisson = params.get("poisson")
    height = params.get("block_height")
    tolerance = params.get("tolerance")
    workers = params.get("workers") or 1
    if pressure is None or not pressure > 0.0:
        raise InputError(f"pressure must be > 0 Pa, got {pressure}")
    if not speeds or any(not (v >= 0.0 and math.isfinite(v)) for v in speeds):
        raise InputError(f"speeds must be non-negative m/s values (0 = static), got {speeds}")
    if method == "fe" and any(v == 0.0 for v in speeds):
        raise InputError("method=fe needs positive speeds; a static indentation curve: static=true")
    depth_points = params.get("depth_points") or 50
    if not 3 <= depth_points <= 2000:
        raise InputError(f"depth_points must be in [3, 2000], got {depth_points}")
    static_pressures = params.get("pressures")
    if static_pressures is not None and (not static_pressures or any(not (p > 0.0 and math.isfinite(p))
                                                                      for p in static_pressures)):
        raise InputError(f"pressures must be positive Pa values, got {static_pressures}")
    if poisson is None or not (-1.0 < poisson <= 0.5):
        raise InputError(f"poisson must be in (-1, 0.5], got {poisson}")
    if height is not None and not height > 0.0:
        raise InputError(f"block_height must be > 0 m, got {height}")
    if height is not None and math.isinf(height):
        height = None  # an infinitely high block is a half-space
    if tolerance is None or not (0.0 < tolerance < 1.0):
        raise InputError(f"tolerance must be in (0, 1), got {tolerance}")
    resolution = params.get("resolution")
    if resolution is not None and resolution < 16:
        raise InputError(f"resolution must be at least 16 points, got {resolution}")

    block = ViscoelasticBlock(material, poisson=poisson, height_m=height)
    _check_modulus(material, terms, speeds, notes)
    mode = params.get("scales") or "combined"
    if method == "fe":
        return _run_fe(params, terms, substrate_text, method, reason, series, material_info, shift, block,
                       pressure, speeds, tolerance, workers, notes, t0, yeoh, yeoh_info)
    for t in terms:
        notes.extend(t.notes)
    if mode == "separate" and len(terms) > 1:
        groups = terms
        notes.append("scales computed separately at the nominal pressure and mu summed (thesis 4.3.2); "
                     "contact area = product of the scales' fractions, indentation from the largest scale")
    else:
        groups = [terms[0] if len(terms) == 1 else SumProfile(tuple(terms))]
    curves = [solve_curve(g, block, pressure, speeds, tolerance=tolerance, resolution=resolution, workers=workers)
              for g in groups]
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
    if not converged:
        notes.append(f"the resolution ladder stopped before reaching the tolerance {tolerance:g} "
                     f"(error estimates: mu {max(err_per_speed):.2g}, contact area {max(area_err):.2g})")
    stuck = [v for c in curves for v, s in zip(speeds, c.states) if not s.iteration_converged]
    if stuck:
        notes.append(f"the contact iteration stopped at its iteration limit for v = "
                     f"{', '.join(f'{v:g}' for v in sorted(set(stuck)))} m/s")
    # On a rough profile some spots always just touch (a patch of one or two grid points); what
    # makes the result unreliable is load on unresolved patches.
    unresolved = max(s.unresolved_load_fraction for c in curves for s in c.states)
    if unresolved > 0.02:
        narrowest = min(s.narrowest_contact_nodes for c in curves for s in c.states)
        notes.append(f"{100 * unresolved:.0f} % of the load sits on contact patches narrower than 5 grid points "
                     f"(the narrowest: {narrowest}): the contact is not resolved and mu, contact area and "
                     "pressure are unreliable (raise resolution, or check the material)")
    if max(area_err) > tolerance:
        notes.append(f"the contact-area fraction is less accurate than mu: estimated relative error "
                     f"{max(area_err):.2g} at {curves[0].resolution} points (raise resolution for more)")
    slopes_in_contact = [float(np.abs(g.sample(c.resolution)[2][c.states[i].pressure_Pa > 0]).max(initial=0.0))
                         for g, c in zip(groups, curves) for i in range(n_speeds)]
    if max(slopes_in_contact) > 0.5:
        notes.append(f"slopes up to {max(slopes_in_contact):.2f} in the contact: beyond the small-slope "
                     "(small-strain) assumption of the linear method; the FE method would be more accurate")

    states = main.states
    data = {
        "speeds_m_s": [float(v) for v in speeds],
        "mu_hys": mu,
        "contact_area_fraction": area,
        **_indentation_keys(states),
        "mu_hys_energy": mu_energy,
        "energy_balance_error": max(balance),
        "method": method,
        "method_reason": reason,
        "wall_time_s": 0.0,
        "resolution": main.resolution if len(curves) == 1 else [c.resolution for c in curves],
        "error_estimate": max(err_per_speed),
        "error_estimate_per_speed": err_per_speed,
        "error_estimate_method": "max(|mu_N - mu_N/2|, |mu_N/2 - mu_N/4|) / |mu_N|, N surface points per period",
        "contact_area_error_estimate": max(area_err),
        "tolerance": tolerance,
        "converged": converged,
        "resolution_ladder": [c.ladder for c in curves] if len(curves) > 1 else main.ladder,
        "pressure_Pa": float(pressure),
        "poisson": float(poisson),
        "block_height_m": None if height is None else float(height),
        "block_length_m": None,
        "substrate": substrate_text,
        "substrate_scales": [g.describe() for g in groups],
        "period_m": [float(g.period_m) for g in groups] if len(groups) > 1 else float(groups[0].period_m),
        "scales": mode,
        "material": {**{k: v for k, v in material_info.items() if k != "reference_temperature_C"},
                     "G0_Pa": series.G0, "g_inf": series.g_inf, "n_terms": len(series.g),
                     "G_relaxed_Pa": float(block.relaxed_shear_modulus)},
        "temperature": shift,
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
    data["dissipation_profile"] = _spectral_dissipation_profiles(groups, curves, block, speeds, params)
    data["dissipation_profile_method"] = (
        "spectral: q(y) = sum_n 2 omega_n Im(s_n : conj e_n), the x-mean loss of each surface harmonic's "
        "plane-strain field (Airy stress function, bonded back), summed over the scales; fit: least squares "
        "on ln q against y over the depths where q >= 1e-4 max q")
    if params.get("static"):
        data["static_indentation"] = _static_curve(groups, curves, block, params, pressure)
    tables = _tables(data, states)
    data["wall_time_s"] = time.perf_counter() - t0
    return Result(data=data, tables=tables, warnings=[n for n in notes if "not applied" in n or "ladder" in n
                                                      or "small-slope" in n or "less accurate" in n
                                                      or "iteration limit" in n or "not resolved" in n
                                                      or "glassy modulus" in n])


def _run_fe(params, terms, substrate_text, method, reason, series, material_info, shift, block, pressure,
            speeds, tolerance, workers, notes, t0, yeoh=None, yeoh_info=None) -> Result:
    """The time-domain FE method (``labfric.contact.fe``, or ``labfric.contact.fe_finite`` with a
    ``yeoh`` model): every speed at the resolution (``resolution`` = P2 elements per substrate
    period, 4 time steps per element width so that the substrate moves half a node spacing per
    step) and at half of it for the error estimate. The finite-strain contact Newton needs about
    32 elements per period on a steep profile (the multi-indenter), so its coarse rung is never
    below 32 unless the fine one is (48 elements: 32; its estimate is then conservative)."""
    from labfric.contact.fe import FEResolution, solve_fe_curve
    from labfric.contact.substrates import SumProfile

    if block.height_m is None:
        raise InputError("method=fe needs a finite block_height (m)")
    length = params.get("block_length")
    if length is not None and not length > 0.0:
        raise InputError(f"block_length must be > 0 m, got {length}")
    try:
        from labfric.contact.fe import prony_for_time_domain

        prony_for_time_domain(block.material)
    except ValueError as exc:
        raise InputError(f"method=fe: {exc}") from None
    profile = terms[0] if len(terms) == 1 else SumProfile(tuple(terms))
    if params.get("scales") == "separate" and len(terms) > 1:
        notes.append("scales=separate is not used by method=fe: the scales are combined in one profile")
    for t in terms:
        notes.extend(t.notes)
    elements = int(params.get("resolution") or (48 if yeoh is not None else 64))
    if elements < 8:
        raise InputError(f"resolution (FE elements per period) must be at least 8, got {elements}")
    resolution = FEResolution(elements, 4 * elements)
    coarse = None
    if yeoh is not None:
        coarse_elements = max(elements // 2, min(32, elements - 8))
        coarse = FEResolution(coarse_elements, 4 * coarse_elements, 1.0 + 2.0 * (resolution.growth - 1.0))
    if profile.period_m / profile.smallest_wavelength_m * 8 > elements:
        notes.append(f"{elements} elements per period resolve the finest scale "
                     f"({profile.smallest_wavelength_m:g} m) with fewer than 8 elements: raise resolution")
    try:
        curve = solve_fe_curve(profile, block, pressure, speeds, resolution, block_length_m=length,
                               workers=workers, steady_tol=min(1e-3, 0.1 * tolerance), yeoh=yeoh,
                               coarse_resolution=coarse)
    except ValueError as exc:
        raise InputError(f"method=fe: {exc}") from None
    except RuntimeError as exc:  # the finite-strain contact Newton gave up
        raise InputError(f"method=fe, finite strain: {exc} (raise resolution: on a steep profile the contact "
                         "needs about 32 P2 elements per period or more)") from None
    states = curve.states
    mu = [s.mu for s in states]
    mu_energy = [s.mu_energy for s in states]
    balance = [s.energy_balance for s in states]
    estimate = curve.error_estimate
    converged = max(estimate) <= tolerance and all(s.steady for s in states)
    if max(estimate) > tolerance:
        notes.append(f"the FE error estimate {max(estimate):.2g} (against the coarser rung) exceeds the "
                     f"tolerance {tolerance:g}: raise resolution")
    unsteady = [s.speed_m_s for s in states + curve.coarse if not s.steady]
    if unsteady:
        notes.append("no periodic steady state within the simulated periods for v = "
                     + ", ".join(f"{v:g}" for v in sorted(set(unsteady))) + " m/s (the last period is reported)")
    data = {
        "speeds_m_s": [float(v) for v in speeds],
        "mu_hys": mu,
        "contact_area_fraction": [s.contact_fraction for s in states],
        **_indentation_keys(states),
        "mu_hys_energy": mu_energy,
        "energy_balance_error": max(balance),
        "method": method,
        "method_reason": reason,
        "wall_time_s": 0.0,
        "resolution": resolution.describe(),
        "error_estimate": max(estimate),
        "error_estimate_per_speed": estimate,
        "error_estimate_method": ("|mu_h - mu_2h| / |mu_h|: the FE result against half the elements and time steps"
                                  if coarse is None else
                                  f"|mu_h - mu_H| / |mu_h|: the FE result against {coarse.elements_per_period} "
                                  "elements per period and 4 time steps per element"),
        "strain": "finite" if yeoh is not None else "small",
        "tolerance": tolerance,
        "converged": converged,
        "pressure_Pa": float(pressure),
        "poisson": float(block.poisson),
        "block_height_m": float(block.height_m),
        "block_length_m": None if length is None else float(length),
        "substrate": substrate_text,
        "substrate_scales": [profile.describe()],
        "period_m": float(profile.period_m),
        "scales": "combined",
        "material": {**{k: v for k, v in material_info.items() if k != "reference_temperature_C"},
                     "G0_Pa": series.G0, "g_inf": series.g_inf, "n_terms": len(series.g),
                     "G_relaxed_Pa": float(block.relaxed_shear_modulus)},
        "temperature": shift,
        "solver": {"periods": [s.periods for s in states], "steady": [s.steady for s in states],
                   "steady_change": [s.steady_change for s in states], "dofs": states[0].n_dofs,
                   "time_steps": [s.steps for s in states],
                   "mu_hys_half_resolution": [s.mu for s in curve.coarse],
                   **({"coarse_resolution": coarse.describe(),
                       "contact_tensile_max": [float(getattr(s, "contact_tensile_max", 0.0)) for s in states]}
                      if coarse is not None else {})},
        "pressure_profiles": _profiles(states, PROFILE_POINTS_IN_RESULT),
        "notes": notes,
    }
    if yeoh_info is not None:
        data["hyperelastic"] = yeoh_info
    if length is not None:
        data["dissipation_split"] = [s.dissipation_split for s in states]
    data["dissipation_profile"] = [_profile_entry(s.speed_m_s, s.dissipation_profile["depth_m"],
                                                  s.dissipation_profile["q_W_m3"]) for s in states]
    data["dissipation_profile_method"] = (
        "fe: the energy dissipated in the Prony arms over the last period at each quadrature point, divided "
        "by the period, averaged over x in each mesh row (depth = row centre); fit: least squares on ln q "
        "against y over the rows where q >= 1e-4 max q")
    if params.get("static"):
        from labfric.contact.fe import solve_fe_static

        pressures = [float(p) for p in (params.get("pressures") or [pressure])]
        if yeoh is not None:
            from labfric.contact.fe_finite import solve_fe_finite_static

            try:
                static = solve_fe_finite_static(profile, block, pressures, resolution, block_length_m=length, yeoh=yeoh)
            except RuntimeError as exc:
                raise InputError(f"static, finite strain: {exc} (raise resolution)") from None
        else:
            static = solve_fe_static(profile, block, pressures, resolution, block_length_m=length)
        data["static_indentation"] = {
            "pressures_Pa": pressures, "indentation_m": [s["indentation_m"] for s in static],
            "contact_area_fraction": [s["contact_area_fraction"] for s in static],
            "approach_m": [s["approach_m"] for s in static], "resolution": resolution.describe(),
            "modulus": ("the relaxed Yeoh energy at finite strain (the long-time limit of a hold)" if yeoh is not None
                        else "relaxed (long-time) shear modulus G_inf = G0 g_inf, elastic contact"),
            "G_relaxed_Pa": float(block.relaxed_shear_modulus),
            "indentation_definition": "mean depth of the rubber surface below the plane of the asperity tips"}
    tables = _tables(data, states)
    data["wall_time_s"] = time.perf_counter() - t0
    return Result(data=data, tables=tables, warnings=[n for n in notes if "not applied" in n or "exceeds" in n
                                                      or "steady state" in n or "raise resolution" in n
                                                      or "glassy modulus" in n or "differs from the Prony" in n])


def _profile_entry(speed: float, depths, q) -> dict:
    from labfric.contact.spectral import exponential_fit

    Q0, a, r2 = exponential_fit(depths, q)
    return {"speed_m_s": float(speed), "depth_m": [float(y) for y in depths], "q_W_m3": [float(v) for v in q],
            "Q0_W_m3": Q0, "a_1_m": a, "r_squared": r2}


def _spectral_dissipation_profiles(groups, curves, block, speeds, params) -> list[dict]:
    """Per speed, the x-mean dissipation density q(y) (W/m^3) against the depth below the surface,
    from the harmonic solution (``contact.spectral.dissipation_profile``), summed over the scales
    when they are computed separately, and its exponential fit. The depths are log-spaced from
    1/1000 of the largest period to the block height (2 periods for a half-space)."""
    from labfric.contact.spectral import default_depths, dissipation_profile

    period = max(float(g.period_m) for g in groups)
    depths = default_depths(period, block.height_m, int(params.get("depth_points") or 50))
    out = []
    for i, v in enumerate(speeds):
        q = sum(dissipation_profile(c.states[i], block, depths) for c in curves)
        out.append(_profile_entry(v, depths, q))
    return out


def _static_curve(groups, curves, block, params, pressure) -> dict:
    """The static indentation curve (load only): the elastic contact of the block with the relaxed
    (long-time) modulus G_inf = G0 g_inf, i.e. the steady state at zero speed (every harmonic sees
    omega = 0), at each pressure of ``pressures`` (default the nominal pressure), on the combined
    profile. It is the end state of an infinitely long hold; a hold of t_hold that is short against
    the longest relaxation time would be stiffer (G(t_hold) > G_inf). Resolution: ``resolution`` or
    the sliding curve's, with N/2 and N/4 for the error estimates (as ``error_estimates``)."""
    from labfric.contact.spectral import error_estimates, solve_steady_contact
    from labfric.contact.substrates import SumProfile

    profile = groups[0] if len(groups) == 1 else SumProfile(tuple(groups))
    n = int(params.get("resolution") or max(c.resolution for c in curves))
    pressures = [float(p) for p in (params.get("pressures") or [pressure])]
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


def _profiles(states, points: int) -> dict:
    """The pressure and rubber surface at the lowest, middle and highest speed (every speed is in
    the ``contact_pressure`` table), x measured from the highest tip (so a contact is not cut by
    the period's ends): over one period at <= ``points`` points, and in ``contact`` the window
    around the loaded nodes at <= ``points`` points (contacts are narrow)."""
    states = [states[i] for i in sorted({0, len(states) // 2, len(states) - 1})]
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


def _tables(data: dict, states) -> dict:
    import pandas as pd

    summary = pd.DataFrame({
        "speed_m_s": data["speeds_m_s"], "mu_hys": data["mu_hys"], "mu_hys_energy": data["mu_hys_energy"],
        "error_estimate": data["error_estimate_per_speed"],
        "contact_area_fraction": data["contact_area_fraction"], "indentation_m": data["indentation_m"],
        "indentation_cycle_amplitude_m": data["indentation_cycle_amplitude_m"],
        "indentation_cavity_centre_m": data["indentation_cavity_centre_m"]})
    # every grid point up to 8192 (a finer grid is thinned), all speeds side by side
    n = states[0].x_m.size
    stride = max(1, n // 8192)
    columns = {"x_m": states[0].x_m[::stride], "substrate_z_m": states[0].z_m[::stride]}
    for s in states:
        columns[f"pressure_Pa_v={s.speed_m_s:.4g}"] = s.pressure_Pa[::stride]
    for s in states:
        columns[f"surface_z_m_v={s.speed_m_s:.4g}"] = s.surface_m[::stride]
    tables = {"hysteresis": summary, "contact_pressure": pd.DataFrame(columns)}
    if data.get("dissipation_profile"):
        profiles = data["dissipation_profile"]
        table = {"depth_m": profiles[0]["depth_m"]}
        for item in profiles:
            table[f"q_W_m3_v={item['speed_m_s']:.4g}"] = item["q_W_m3"]
        tables["dissipation_profile"] = pd.DataFrame(table)
    if data.get("static_indentation"):
        st = data["static_indentation"]
        tables["static_indentation"] = pd.DataFrame({"pressure_Pa": st["pressures_Pa"],
                                                     "indentation_m": st["indentation_m"],
                                                     "contact_area_fraction": st["contact_area_fraction"]})
    return tables


# ---------------------------------------------------------------------------------------------
# figures and report
# ---------------------------------------------------------------------------------------------

def plot_hysteresis(result: Result) -> dict:
    from matplotlib.figure import Figure

    d = result.data
    v = np.asarray(d["speeds_m_s"])
    figures = {}

    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    ax.semilogx(v, d["mu_hys"], "o-", label="pressure on the slopes")
    ax.semilogx(v, d["mu_hys_energy"], "x--", label="dissipated energy")
    for item in d.get("mu_hys_per_scale", []):
        ax.semilogx(v, item["mu_hys"], ":", label=item["scale"])
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("mu_hys")
    ax.set_title(f"hysteresis friction, p0 = {d['pressure_Pa'] / 1e6:.3g} MPa")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    figures["hysteresis_mu"] = fig

    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    ax.semilogx(v, d["contact_area_fraction"], "o-")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("real contact area fraction")
    ax.grid(True, which="both", alpha=0.3)
    figures["hysteresis_contact_area"] = fig

    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    mean = np.asarray(d["indentation_m"]) * 1e6
    deepest = np.asarray(d["indentation_max_m"]) * 1e6
    swing = 2.0 * np.asarray(d["indentation_cycle_amplitude_m"]) * 1e6
    ax.semilogx(v, mean, "o-", label="mean over a cycle")
    ax.fill_between(v, deepest - swing, deepest, alpha=0.2, label="range over a cycle")
    ax.semilogx(v, np.asarray(d["indentation_cavity_centre_m"]) * 1e6, "s--", label="cavity centre")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("indentation below the tip plane (um)")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    figures["hysteresis_indentation"] = fig

    prof = d["pressure_profiles"]
    x = np.asarray(prof["x_from_tip_m"]) * 1e3
    xc = np.asarray(prof["contact"]["x_from_tip_m"]) * 1e3
    fig = Figure(figsize=(6, 6))
    ax, bx = fig.subplots(2, 1)
    for i in range(len(prof["speeds_m_s"])):
        label = f"v = {prof['speeds_m_s'][i]:.3g} m/s"
        ax.plot(xc, np.asarray(prof["contact"]["pressure_Pa"][i]) / 1e6, label=label)
        bx.plot(x, np.asarray(prof["surface_z_m"][i]) * 1e6, label=label)
    bx.plot(x, np.asarray(prof["substrate_z_m"]) * 1e6, "k-", lw=1, label="substrate")
    ax.set_ylabel("contact pressure (MPa)")
    ax.set_xlabel("x from the tip (mm); the rubber moves in +x")
    bx.set_ylabel("height (um)")
    bx.set_xlabel("x from the tip (mm)")
    fig.tight_layout()
    ax.legend(fontsize=8)
    bx.legend(fontsize=8)
    figures["hysteresis_pressure_profile"] = fig

    profiles = [p for p in d.get("dissipation_profile") or [] if max(p["q_W_m3"], default=0.0) > 0.0]
    if profiles:
        fig = Figure(figsize=(6, 4))
        ax = fig.add_subplot()
        for i, item in enumerate(profiles):
            y = np.asarray(item["depth_m"])
            color = f"C{i % 10}"
            ax.semilogy(y * 1e3, item["q_W_m3"], "-", color=color,
                        label=f"v = {item['speed_m_s']:.3g} m/s (fit R^2 = {item['r_squared']:.2f})")
            ax.semilogy(y * 1e3, item["Q0_W_m3"] * np.exp(-item["a_1_m"] * y), ":", color=color)
        ax.set_xlabel("depth below the rubber surface (mm)")
        ax.set_ylabel("mean dissipation density q (W/m^3)")
        ax.set_title("dissipation against depth (dotted: Q0 exp(-a y))")
        ax.legend(fontsize=6)
        ax.grid(True, which="both", alpha=0.3)
        figures["hysteresis_dissipation_profile"] = fig

    static = d.get("static_indentation")
    if static:
        fig = Figure(figsize=(6, 4))
        ax = fig.add_subplot()
        pressures = np.asarray(static["pressures_Pa"]) / 1e6
        ax.plot(pressures, np.asarray(static["indentation_m"]) * 1e6, "o-")
        ax.set_xlabel("nominal pressure (MPa)")
        ax.set_ylabel("static indentation (um)")
        ax.set_title("static indentation, relaxed modulus")
        ax.grid(True, alpha=0.3)
        figures["hysteresis_static_indentation"] = fig
    return figures


def _resolution_text(resolution) -> str:
    if isinstance(resolution, dict):  # method=fe
        return (f"{resolution['elements_per_period']} P2 elements and {resolution['steps_per_period']} time steps "
                "per substrate period")
    return f"{resolution} points per period"


def report_hysteresis(result: Result) -> ReportSection:
    import pandas as pd

    d = result.data
    table = pd.DataFrame({"speed (m/s)": d["speeds_m_s"], "mu_hys": d["mu_hys"],
                          "contact area fraction": d["contact_area_fraction"],
                          "indentation (um)": np.asarray(d["indentation_m"]) * 1e6,
                          "cycle amplitude (um)": np.asarray(d["indentation_cycle_amplitude_m"]) * 1e6})
    temperature = d.get("temperature", {})
    height = "infinite" if d["block_height_m"] is None else f"{d['block_height_m'] * 1e3:.3g} mm"
    html = (f"<p>Method: <b>{d['method']}</b> ({d['method_reason']}). Substrate {d['substrate']}, "
            f"nominal pressure {d['pressure_Pa'] / 1e6:.3g} MPa, block height {height}, "
            f"Poisson's ratio {d['poisson']:g}. Material: {d['material']['source']}; temperature shift: "
            f"{temperature.get('source', 'none')}.</p>"
            f"<p>Resolution {_resolution_text(d['resolution'])}; estimated relative error of mu "
            f"{d['error_estimate']:.2g} (tolerance {d['tolerance']:g}); energy balance (dissipation vs "
            f"work of the tangential force) within {d['energy_balance_error']:.2g}; computed in "
            f"{d['wall_time_s']:.2f} s.</p>")
    if d.get("notes"):
        html += "<ul>" + "".join(f"<li>{n}</li>" for n in d["notes"]) + "</ul>"
    figures = plot_hysteresis(result)
    captions = {"hysteresis_mu": "Hysteresis friction coefficient against sliding speed",
                "hysteresis_contact_area": "Real contact area fraction against sliding speed",
                "hysteresis_indentation": "Indentation of the rubber into the cavities against sliding speed",
                "hysteresis_pressure_profile": "Contact pressure and rubber surface over one period",
                "hysteresis_dissipation_profile": "Mean dissipation density against depth with the exponential fit "
                                                  "Q0 exp(-a y) (input to the heat build-up)",
                "hysteresis_static_indentation": "Static indentation against nominal pressure (relaxed modulus)"}
    tables = [("Hysteresis friction per speed", table)]
    if d.get("dissipation_profile"):
        tables.append(("Dissipation density fit q(y) = Q0 exp(-a y) per speed", pd.DataFrame({
            "speed (m/s)": [p["speed_m_s"] for p in d["dissipation_profile"]],
            "Q0 (W/m^3)": [p["Q0_W_m3"] for p in d["dissipation_profile"]],
            "a (1/m)": [p["a_1_m"] for p in d["dissipation_profile"]],
            "R^2 (on ln q)": [p["r_squared"] for p in d["dissipation_profile"]]})))
    if d.get("static_indentation"):
        st = d["static_indentation"]
        tables.append(("Static indentation (relaxed modulus)", pd.DataFrame({
            "pressure (MPa)": np.asarray(st["pressures_Pa"]) / 1e6,
            "indentation (um)": np.asarray(st["indentation_m"]) * 1e6,
            "contact area fraction": st["contact_area_fraction"]})))
    return ReportSection(title="Hysteresis friction", html=html,
                         figures=[(captions[k], f) for k, f in figures.items()],
                         tables=tables, order=60)


ANALYSIS = Analysis(
    name="hysteresis",
    function=run_hysteresis,
    version=VERSION,
    description="hysteresis friction mu_hys(v), contact area and indentation on a rigid substrate "
                "(steady-state periodic spectral method, or time-domain finite elements for a finite block)",
    inputs=("surface.profile",),
    uses=("prony", "mastering", "hyperelastic", "profile_scales"),
    parameters=PARAMETERS,
    plot=plot_hysteresis,
    report=report_hysteresis,
    # the material may come from the scene's material name when there is no prony result
    scene_keys=("material",),
    headline=({"path": "mu_hys", "label": "µ_hys", "unit": "", "over": "speeds_m_s"},
              {"path": "contact_area_fraction", "label": "contact area fraction", "unit": "", "over": "speeds_m_s"}),
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
