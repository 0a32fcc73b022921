"""Dewetting of the lubricant film between rubber and substrate against the sliding speed
(thesis section 4.5.2, Eq. 113; physics.md section 6), and - with a ``hysteresis`` result - the
predicted dry-patch fraction alpha(v) of every lubricant.

With a ``hysteresis`` result (the default in the sample scene) the step runs the squeeze-out model
of ``labfric.models.squeeze_out`` (its docstring derives it): every contact patch of the hysteresis
solution (width, mean pressure; from its ``contact_pressure`` table) drains its film by Reynolds
squeeze flow down to the rupture thickness h_r = (2|S| a_m^2/p)^(1/3), then a dry patch grows at
v_d = S^2/(h_r eta E'); alpha(v) is the dry fraction of the real contact area within the contact
time w/v: of the micro contacts inside the patches where a finer scale is known (the dry run touches
those same micro contacts, so alpha = mu_adh,wet / mu_adh,dry, Eq. 114, is their dry share; the
squeeze_out docstring, point 6), times the work of separation under the liquid over the dry one,
W_wet / W_dry = -S / (gamma_R + gamma_F - gamma_RF) from the ``spreading`` result (point 8; 1 with a
warning when the spreading step could not give W_dry). A finer scale's crests are the substrate's
(``micro_frame = substrate``, the default; squeeze_out point 10): fixed while the rubber streams
over them, each squeezes the film from the valley's full gap only while the film crosses it (4 b / v)
and is dry when that reaches its rupture film and the dewetting front outruns the rubber (v_d > v);
``micro_frame = rubber`` lets them travel with the rubber through the macro patch (points 5 and 5c:
a texture on the rubber; the model before version 13). With ``drainage = rough`` (and the block's
``block_length`` and ``block_width``) only the share of the dry contact that the substrate's texture
has drained while under the block can dry (``labfric.models.squeeze_rough``, Lorenz & Persson's
squeeze-out through the roughness; squeeze_out point 9): the micro wave's grooves drain along their
crests to the block's sides, a measured band across each patch; columns ``drained_share`` and
``sealed_share`` (the real contact in patches whose texture percolates and keeps sealed pools).
Output ``model`` = ``squeeze_out``, ``alpha_predicted`` {liquid: [alpha per speed]} on
``speeds_m_s`` (the given speeds and ``points_per_decade`` between them), ``work_of_separation``
{liquid: {ratio, known, W_dry_mN_m, W_wet_mN_m}}, ``points`` (with ``dry_share`` and ``work_ratio``) and the
per-speed diagnostics (rupture thickness, squeeze and contact times, largest v_d, counts of
patches outside the model's range). Needs per liquid: viscosity, density and molar mass (the
molecular size), optionally the speed of sound (built in for water; a ``liquid_table`` CSV for the
others); S from ``spreading``. It warns with the numbers when a rupture film would be thinner than
a molecule, v_d exceeds the liquid's speed of sound, or a speed lies outside the hysteresis step's
solved speeds.

Without a hysteresis result the step is the thesis' own Eq. 113 evaluation below (Hamrock-Dowson
film; it predicts no alpha):

    v_d = S^2 / (h_min eta E')

S the spreading coefficient (from ``spreading``; S in N/m here), eta the liquid's viscosity, E' the
rubber's storage (Young's) modulus at the excitation frequency f = v / lambda of the substrate's
asperities, and h_min the minimum film thickness of the lubricated asperity contact. v_d / v > 1
means the film can dewet while an asperity passes (dry patches); < 1 that it is squeezed too
little time.

h_min is Hamrock & Dowson's minimum film thickness of a point contact in the isoviscous-elastic
(soft EHL) regime (J. Lubr. Technol. 100 (1978) 236-245), see ``labfric.models.surface_physics``:
    h_min = R 7.43 (1 - 0.85 exp(-0.31 k)) U^0.65 W^-0.21,  U = eta (v/2) / (E_eff R),  W = w / (E_eff R^2),
with E_eff = 2 E' / (1 - nu^2) (rigid substrate), the asperity tip radius R, the load per asperity
w and k = 1 (a spherical tip). Like the thesis, it ignores the substrate's roughness. It holds when
(i) the dry contact is a small-strain Hertz contact (contact radius a < 0.3 R), (ii) the elastic
deformation shapes the film (h_min < 0.1 of the Hertz approach a^2/R; else the contact is
"rigid-isoviscous"), (iii) the film is a continuum (h_min > 1 nm); each point outside is flagged
and warned about. The default asperity is the substrate's first scale: R = its tip radius (or the
sinusoid's own crest radius), w = pressure * lambda^2 (one asperity per lambda x lambda of nominal
area); the parameters ``asperity_radius`` and ``asperity_load`` set them.

E'(f): the ``storage_modulus`` parameter (Pa), else the ``prony`` result
(E' = 2 (1 + nu) G'(2 pi f)), else the ``mastering`` master curve (log-log interpolation of the
storage modulus; flat outside the measured range, with a warning). DMA in shear (ARES) gives G';
``modulus=young`` says the master curve is already a Young's modulus (tension, Eplexor). With a
``mastering`` result the frequency is shifted to its reference temperature by its WLF law when the
test temperature differs.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.models import liquids as liquid_db
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result, lookup
from labfric.errors import InputError
from labfric.headline import Headline
from labfric.models.surface_physics import effective_modulus, hamrock_dowson_soft_min_film
from labfric.models import squeeze_out, squeeze_rough

FILM_FORMULA = ("Hamrock & Dowson (1978), soft EHL (isoviscous-elastic) point contact: "
                "h_min = R 7.43 (1 - 0.85 exp(-0.31 k)) U^0.65 W^-0.21")
MAX_CONTACT_RATIO = 0.3
MAX_FILM_TO_APPROACH = 0.1
MIN_FILM_M = 1e-9


def _substrate_geometry(params, scene):
    """(wavelength, asperity radius, notes) from the parameters or the scene's substrate profile."""
    wavelength = params.get("wavelength")
    radius = params.get("asperity_radius")
    notes = []
    spec = lookup(scene, "substrate.profile")
    if (wavelength is None or radius is None) and spec:
        from labfric.contact.substrates import SineProfile, SumProfile, parse_substrate

        profile = parse_substrate(str(spec))
        scales = list(profile.parts) if isinstance(profile, SumProfile) else [profile]
        first = max(scales, key=lambda scale: max(scale.wavelengths_m))  # the macro scale
        if wavelength is None:
            wavelength = float(max(profile.wavelengths_m))
            notes.append(f"wavelength {wavelength:g} m from the scene's substrate profile")
        if radius is None and isinstance(first, SineProfile):
            radius = float(first.tip_radius or first.natural_tip_radius)
            notes.append(f"asperity radius {radius:g} m from the substrate profile's "
                         f"{'tip radius' if first.tip_radius else 'crest curvature'}")
    if wavelength is None:
        raise InputError("dewetting: give the substrate wavelength (parameter wavelength, m) or a scene substrate profile")
    if radius is None:
        raise InputError("dewetting: give the asperity tip radius (parameter asperity_radius, m)")
    return float(wavelength), float(radius), notes


def _modulus_function(inputs: Inputs, params: dict, warnings: list):
    """E'(f) in Pa (Young's storage modulus) as a function of frequency (Hz), and its source."""
    nu = params["poisson"]
    to_young = (lambda g: g) if params["modulus"] == "young" else (lambda g: 2.0 * (1.0 + nu) * g)
    if params.get("storage_modulus") is not None:
        E = float(params["storage_modulus"])
        return (lambda f: np.full_like(np.asarray(f, float), E)), "parameter storage_modulus"
    shift = 1.0
    mastering = inputs.results.get("mastering")
    T = params.get("temperature")
    if mastering is not None and T is not None:
        wlf = mastering.data.get("wlf") or {}
        Tref = mastering.data.get("reference_temperature_C")
        if wlf.get("C1") is not None and Tref is not None and abs(T - Tref) > 1e-9:
            from labfric.models.viscoelastic import wlf_log10_aT

            shift = 10.0 ** float(wlf_log10_aT(T, wlf["C1"], wlf["C2"], Tref))
    prony = inputs.results.get("prony")
    if prony is not None:
        from labfric.models.viscoelastic import PronySeries

        # a prony series fitted at its own temperature (prony's reference_temperature_C) shifts from there
        Tp = prony.data.get("reference_temperature_C")
        wlf = (mastering.data.get("wlf") or {}) if mastering is not None else {}
        Tm = mastering.data.get("reference_temperature_C") if mastering is not None else None
        if T is not None and Tp is not None and Tm is not None and wlf.get("C1") is not None:
            from labfric.models.viscoelastic import wlf_log10_aT, wlf_rereference

            C1, C2 = wlf_rereference(float(wlf["C1"]), float(wlf["C2"]), float(Tm), float(Tp))
            shift = 10.0 ** float(wlf_log10_aT(T, C1, C2, Tp))

        series = PronySeries.from_dict(prony.data)
        return (lambda f: to_young(series.storage(2.0 * math.pi * np.asarray(f, float) * shift))), \
            f"prony result{'' if shift == 1.0 else f' (a_T = {shift:.3g})'}"
    if mastering is not None and mastering.data.get("master_curve"):
        curve = pd.DataFrame(mastering.data["master_curve"]).sort_values("frequency_Hz")
        curve = curve[(curve["frequency_Hz"] > 0) & (curve["storage_modulus_Pa"] > 0)]
        lf = np.log10(curve["frequency_Hz"].to_numpy(float))
        lg = np.log10(curve["storage_modulus_Pa"].to_numpy(float))
        lf, first = np.unique(lf, return_index=True)
        lg = lg[first]

        def E_of(f):
            x = np.log10(np.asarray(f, float) * shift)
            if np.any(x < lf[0]) or np.any(x > lf[-1]):
                warnings.append(f"excitation frequencies outside the master curve ({10 ** lf[0]:.3g}-{10 ** lf[-1]:.3g} Hz): "
                                "E' held at the end value")
            return to_young(10.0 ** np.interp(x, lf, lg))

        return E_of, f"mastering master curve{'' if shift == 1.0 else f' (a_T = {shift:.3g})'}"
    raise InputError("dewetting: the rubber's storage modulus is unknown: give a prony or mastering result, "
                     "or parameter storage_modulus (Pa)")


def _liquid_cases(inputs: Inputs, params: dict) -> list[dict]:
    table = liquid_db.read_liquid_table(params["liquid_table"]) if params.get("liquid_table") else None
    cases = []
    if params.get("spreading_coefficient") is not None:
        from labfric.models.liquids import parse_names

        lubricants = parse_names(lookup(inputs.scene or {}, "conditions.lubricant"))
        name = params.get("liquid") or (lubricants[0] if lubricants else "liquid")
        cases.append({"liquid": str(name), "S_mN_m": float(params["spreading_coefficient"])})
    elif inputs.results.get("spreading") is not None:
        for s in inputs.results["spreading"].data.get("systems", []):
            if params.get("liquid") and liquid_db.canonical_name(params["liquid"]) != liquid_db.canonical_name(s["liquid"]):
                continue
            cases.append({"liquid": s["liquid"], "S_mN_m": float(s["spreading_coefficient_mN_m"]),
                          "work_ratio": s.get("work_ratio"), "W_dry_mN_m": s.get("work_of_adhesion_dry_mN_m")})
    if not cases:
        raise InputError("dewetting: no spreading coefficient: give a spreading result or parameter "
                         "spreading_coefficient (mN/m)")
    for case in cases:
        if not np.isfinite(case["S_mN_m"]):
            raise InputError(f"dewetting: the spreading coefficient of {case['liquid']!r} is undetermined ({case['S_mN_m']})")
        try:
            known = liquid_db.lookup(case["liquid"], "literature", table)
        except InputError:
            known = None
        eta = params.get("viscosity")
        if eta is None and known is not None:
            eta = known.viscosity_Pa_s
        if not eta:
            raise InputError(f"dewetting: the viscosity of {case['liquid']!r} is unknown: give parameter viscosity "
                             "(Pa s) or a liquid_table with a viscosity_Pa_s column")
        case["viscosity_Pa_s"] = float(eta)
        case["known"] = known
    return cases


def _squeeze_liquid(case: dict) -> squeeze_out.Liquid:
    known = case["known"]
    if known is None or not known.molar_mass_kg_mol or not known.density_kg_m3:
        raise InputError(f"dewetting: the molecular size of {case['liquid']!r} is unknown: give molar_mass_kg_mol "
                         "and density_kg_m3 in a liquid_table (the squeeze-out model's rupture film needs it)")
    return squeeze_out.Liquid(case["liquid"], case["viscosity_Pa_s"],
                              squeeze_out.molecular_size(known.molar_mass_kg_mol, known.density_kg_m3),
                              known.sound_speed_m_s, case["S_mN_m"] * 1e-3, known.stable_film_m or 0.0,
                              1.0 if case.get("work_ratio") is None else float(case["work_ratio"]))


def _patch_sets(hys) -> tuple[list, str]:
    """The contact patches of the hysteresis solution at each solved speed, and where they came from."""
    table = (hys.tables or {}).get("contact_pressure")
    sets = []
    if table is not None and "x_m" in table:
        x = table["x_m"].to_numpy(float)
        for col in table.columns:
            if str(col).startswith("pressure_Pa_v="):
                w, p, prof = squeeze_out.contact_patches(x, table[col].to_numpy(float), profiles=True)
                sets.append(squeeze_out.PatchSet(float(str(col).split("=", 1)[1]), w, p, prof))
        source = f"hysteresis contact_pressure table ({x.size} points per period)"
    else:
        prof = (hys.data or {}).get("pressure_profiles") or {}
        x = np.asarray(prof.get("x_from_tip_m") or [], float)
        for v, p in zip(prof.get("speeds_m_s") or [], prof.get("pressure_Pa") or []):
            w, pm, prof = squeeze_out.contact_patches(x, np.asarray(p, float), profiles=True)
            sets.append(squeeze_out.PatchSet(float(v), w, pm, prof))
        source = f"hysteresis pressure_profiles ({x.size} points per period, coarser than the solution)"
    sets = [s for s in sets if s.widths_m.size]
    if not sets:
        raise InputError("dewetting: the hysteresis result has no contact pressure field (contact_pressure table "
                         "or pressure_profiles) to take the contact patches from")
    return sets, source


#: the finest lateral scale of the thesis' topography measurements: the white-light / chromatic
#: confocal profilometer resolves 0.5 um laterally (physics.md section 7); the measured granite
#: spectrum is extended down to it, not below (no measurement says what is finer)
PROFILOMETER_LATERAL_RESOLUTION_M = 0.5e-6


def _self_affine_band(rough, params) -> tuple[squeeze_out.SelfAffineBand, str]:
    """The roughness result's self-affine spectrum extended below the profile's sampling: H and
    the PSD prefactor B (C1D = B q^-(1+2H), the geometric mean of C1D q^(1+2H) over its fitted
    band) from the measured profile, from its Nyquist wavelength 2 dx down to ``micro_cutoff``."""
    d = rough.data or {}
    H = d.get("hurst")
    if H is None or not 0.0 < float(H) < 1.0:
        raise InputError(f"dewetting: the roughness result's Hurst exponent ({H}) is not within (0, 1): no "
                         "self-affine spectrum to extend below the measured profile")
    H = float(H)
    profiles = d.get("profiles") or [d]
    psd = (rough.tables or {}).get("psd")
    if psd is None or psd.empty:
        raise InputError("dewetting: the roughness result has no psd table to take the spectrum's level from")
    logs, dx = [], []
    for prof in profiles:
        lo, hi = prof.get("psd_fit_lambda_min_m"), prof.get("psd_fit_lambda_max_m")
        if not lo or not hi:
            continue
        rows = psd[(psd["profile"] == prof.get("profile", psd["profile"].iloc[0]))] if "profile" in psd else psd
        q = rows["q_rad_m"].to_numpy(float)
        c = rows["psd_m3"].to_numpy(float)
        band = (q >= 2 * math.pi / hi) & (q <= 2 * math.pi / lo) & (c > 0)
        logs += list(np.log(c[band] * q[band] ** (1.0 + 2.0 * H)))
        dx.append(float(prof.get("dx_m") or 0.0))
    if not logs or not max(dx, default=0.0):
        raise InputError("dewetting: the roughness result has no fitted self-affine band (psd_fit_lambda_min_m/"
                         "max_m, dx_m) to extend below the measured profile")
    cutoff = float(params.get("micro_cutoff") or PROFILOMETER_LATERAL_RESOLUTION_M)
    long = 2.0 * max(dx)
    if not cutoff < long:
        raise InputError(f"dewetting: micro_cutoff ({cutoff:g} m) must be below the profile's Nyquist wavelength "
                         f"({long:g} m)")
    band = squeeze_out.SelfAffineBand(H, float(np.exp(np.mean(logs))), long, cutoff, float(params["poisson"]))
    return band, (f"self-affine band of the roughness result (H = {H:.3f}, C1D = {band.prefactor:.3g} q^-(1+2H)) "
                  f"extended from {long * 1e6:.3g} um down to {cutoff * 1e6:.3g} um "
                  f"(rms slope {math.sqrt(band.slope_variance()):.3g}, rms height {math.sqrt(band.height_variance()) * 1e6:.3g} um)")


def _micro_scale(hys, params, rough=None, warnings: list | None = None):
    """The finer scale inside the contact patches (first that applies): parameter micro_scale; the
    finest scale of a hysteresis step that solved its scales separately (its pressure field is the
    largest scale's); the thesis' multi-indenter micro wave (its stated geometry,
    ``labfric.contact.substrates.MULTI_INDENTER``) when the hysteresis step solved the multi-indenter
    without it; when the hysteresis step solved a measured profile, the measured self-affine spectrum
    of a ``roughness`` result extended below the profile's sampling (``_self_affine_band``)."""
    from labfric.contact.substrates import MULTI_INDENTER, SineProfile, parse_substrate

    spec, source = params.get("micro_scale"), "parameter micro_scale"
    data = hys.data or {}
    scales = data.get("substrate_scales") or []
    if not spec and data.get("scales") == "separate" and len(scales) > 1:
        spec, source = min(scales, key=lambda t: parse_substrate(t).period_m), "the hysteresis step's finest scale"
    if not spec and str(data.get("substrate", "")).strip().lower().startswith(("multi-indenter", "multiindenter")) \
            and len(scales) == 1:
        spec = (f"sine:wavelength={MULTI_INDENTER['micro_wavelength']:g},"
                f"amplitude={0.5 * MULTI_INDENTER['micro_height']:g}")
        source = "the multi-indenter's stated micro wave (thesis 4.3.2), left out by the hysteresis step"
    measured = [t for t in scales if str(t).startswith("profile:")]
    if not spec and rough is not None and measured:
        # the band belongs to a measured profile: the roughness of another surface says nothing here
        band, source = _self_affine_band(rough, params)
        names = {str(p.get("profile")) for p in ((rough.data or {}).get("profiles") or [])}
        solved = {str(t).split(":", 1)[1] for t in measured}
        if names and not names & solved and warnings is not None:
            warnings.append(f"the roughness result measured {', '.join(sorted(names))}, the hysteresis step solved "
                            f"{', '.join(sorted(solved))}: the micro scale comes from another profile")
        return band, source
    if not spec:
        return None, "one scale (the hysteresis solution's contact patches)"
    micro = parse_substrate(str(spec))
    if not isinstance(micro, SineProfile):
        raise InputError(f"dewetting: micro_scale must be a sine (sine:wavelength=...,amplitude=...), got {spec!r}")
    return (squeeze_out.MicroScale(float(micro.wavelength), float(micro.amplitude), float(params["poisson"])),
            f"micro scale {spec} ({source})")


def _drainage(micro, params: dict, modulus_of, viscosity: float, speeds, sets, cache: dict, contacts: dict):
    """Each patch's drained share of its dry contact (``labfric.models.squeeze_rough``; squeeze_out
    point 9), or None (parameter drainage = none, or no finer scale to drain through). The texture is
    the substrate's: it stays under the block for block_length / v, the time it has to drain. The
    multi-indenter's micro grooves are sealed across the sliding direction by their contact lines, so
    their liquid leaves along them to the block's sides (l = block_width / 2); an isotropic band is
    open across the patch (l = the patch's half-width). Every patch set and speed of one liquid goes
    through the interface shape's dimensionless drain table in one call (``squeeze_rough.DrainTable``:
    the interface depends on the speed only through its pressure scale, E* of a band, p* of a sine)."""
    if params["drainage"] == "none" or micro is None:
        return None, "none"
    length, width = params.get("block_length"), params.get("block_width")
    if not (length and width and length > 0 and width > 0):
        raise InputError("dewetting: drainage = rough needs the rubber block's block_length and block_width (m): "
                         "the time the substrate's texture stays under the block and the grooves' way out")
    band = isinstance(micro, squeeze_out.SelfAffineBand)
    # the isotropic band carries the 3-D macro pressure, sqrt(2) times the line scan's patch pressure
    # (squeeze_out point 5b): then its Persson contact erf(p3 / (E* s)) is point 5b's micro contact
    # share erf(sqrt(2) p / (E* s)), the dry contact that f_drain -> 1 must reach
    load = math.sqrt(2.0) if band else 1.0
    v = np.asarray(speeds, float)
    if "face" not in cache:  # the liquid's only through its viscosity: the rest once per step
        if band:
            # the band's E* at each speed, as squeeze_out.alpha_curve passes it to evaluate
            E = np.array([squeeze_out.band_modulus(micro, float(x), modulus_of, contacts) for x in v])
            face = squeeze_rough.self_affine_band(micro.hurst, micro.prefactor, micro.lambda_long_m,
                                                  micro.lambda_short_m, 1.0)
            scale = E  # the band depends on p / E*
        else:
            E = np.asarray(modulus_of(v / micro.wavelength_m), float) / (1.0 - micro.poisson ** 2)
            face = squeeze_rough.sine_grooves(micro.wavelength_m, micro.amplitude_m, 1.0)
            scale = face.pressure_scale_Pa * E  # p* = pi E* A / lambda
        # the patch sets squeeze_out.alpha_curve evaluates at each speed: the solved speeds around it
        ordered = sorted(sets, key=lambda s: s.speed_m_s)
        pairs = [(i, ordered[m]) for i, (_, lo, hi) in enumerate(squeeze_out.speed_brackets(v, ordered))
                 for m in sorted({lo, hi})]
        n = np.array([s.widths_m.size for _, s in pairs])
        p = np.concatenate([s.pressures_Pa for _, s in pairs]) * load
        ell = np.concatenate([0.5 * s.widths_m for _, s in pairs]) if band else np.full(n.sum(), 0.5 * width)
        at = np.repeat([i for i, _ in pairs], n)
        seal = face.sealing_pressure_Pa * scale[at]  # above it the contact percolates: sealed pools
        edges = np.r_[0, np.cumsum(n)]
        found = {(id(s), round(math.log10(v[i]), 9)): (edges[k], edges[k + 1]) for k, (i, s) in enumerate(pairs)}
        cache.update(face=face, E=E, scale=scale, p=p, ell=ell, at=at, n=n, found=found, sealed_mask=p >= seal,
                     sealed=np.add.reduceat(p >= seal, edges[:-1]))
    c = cache
    shares = squeeze_rough.scaled_residence_means(c["face"], c["p"], c["scale"][c["at"]], viscosity, c["ell"],
                                                  length / v[c["at"]])
    found = c["found"]
    at_speed = {round(math.log10(x), 9): i for i, x in enumerate(v)}

    def prepared(speed, patches, band_modulus):
        """The (lo, hi) slice of the prepared patches, or None (a speed or modulus not prepared)."""
        key = (id(patches), round(math.log10(speed), 9))
        i = at_speed.get(key[1])
        if key in found and (not band or band_modulus is None or math.isclose(band_modulus, c["E"][i], rel_tol=1e-12)):
            return found[key]
        return None

    def pressure_scale(speed, band_modulus):
        E = band_modulus if band else float(np.asarray(modulus_of(np.array([speed / micro.wavelength_m])),
                                                       float)[0]) / (1.0 - micro.poisson ** 2)
        return E if band else c["face"].pressure_scale_Pa * E

    def drained(speed, patches, band_modulus):
        where = prepared(speed, patches, band_modulus)
        if where is not None:
            return shares[where[0]:where[1]]
        # a speed or modulus not prepared: the same table, one call
        ell = 0.5 * patches.widths_m if band else 0.5 * width
        return squeeze_rough.scaled_residence_means(c["face"], load * patches.pressures_Pa,
                                                    pressure_scale(speed, band_modulus), viscosity, ell, length / speed)

    def sealed(speed, patches, band_modulus):
        """Which patches' texture percolates at their (3-D) pressure and keeps sealed pools."""
        where = prepared(speed, patches, band_modulus)
        if where is not None:
            return c["sealed_mask"][where[0]:where[1]]
        return load * patches.pressures_Pa >= c["face"].sealing_pressure_Pa * pressure_scale(speed, band_modulus)

    drained.sealed = sealed

    how = ("isotropic band, open across each patch: l = the patch's half-width" if band
           else f"micro grooves sealed across the sliding direction, drained along them: l = block_width / 2 = {0.5 * width:g} m")
    return drained, f"rough squeeze-out (Lorenz & Persson 2010) under the block for block_length / v ({length:g} m / v); {how}"


def _speed_grid(speeds, solved, per_decade: int) -> np.ndarray:
    lo, hi = math.log10(min(min(speeds), min(solved))), math.log10(max(max(speeds), max(solved)))
    n = max(2, int(round((hi - lo) * per_decade)) + 1) if per_decade > 0 else 0
    grid = np.logspace(lo, hi, n) if n else np.array([])
    return np.unique(np.round(np.r_[speeds, grid], 12))


def _squeeze_out(inputs: Inputs, params: dict, speeds, warnings: list) -> Result:
    sets, patch_source = _patch_sets(inputs.results["hysteresis"])
    E_of, modulus_source = _modulus_function(inputs, params, warnings)
    cases = _liquid_cases(inputs, params)
    v = _speed_grid(speeds, [s.speed_m_s for s in sets], int(params["points_per_decade"]))
    geometry, h0 = params["geometry"], params.get("start_film")
    micro, micro_source = _micro_scale(inputs.results["hysteresis"], params, inputs.results.get("roughness"),
                                       warnings)
    alpha, points, vd_max, hr_min, data_notes, work = {}, [], {}, {}, [], {}
    texture = {}  # the texture's drainage is the liquid's only through its viscosity: the rest once
    contacts = {}  # the contact mechanics per patch set and speed, the same for every liquid
    for case in cases:
        liquid = _squeeze_liquid(case)
        drainage, drainage_source = _drainage(micro, params, E_of, liquid.viscosity_Pa_s, v, sets, texture, contacts)
        curve = squeeze_out.alpha_curve(v, sets, liquid, E_of, geometry, math.inf if h0 is None else float(h0), micro,
                                        drainage, contacts, params["micro_frame"])
        rows = curve["points"]
        if drainage is not None and liquid.spreading_N_m < 0:
            sealed = max(zip(texture["sealed"].tolist(), texture["n"].tolist()))
            data_notes.append(f"{liquid.name}: the texture's drained share of the dry contact is "
                              f"{rows[0]['drained_share']:.3g} at {rows[0]['speed_m_s']:.3g} m/s and "
                              f"{rows[-1]['drained_share']:.3g} at {rows[-1]['speed_m_s']:.3g} m/s"
                              + (f"; up to {sealed[0]} of {sealed[1]} patches keep sealed pools (their contact "
                                 f"percolates, A/A0 >= {squeeze_rough.PERCOLATION_SHARE}), holding "
                                 f"{rows[0]['sealed_share']:.3g} of the real contact at {rows[0]['speed_m_s']:.3g} m/s "
                                 f"and {rows[-1]['sealed_share']:.3g} at {rows[-1]['speed_m_s']:.3g} m/s (column "
                                 "sealed_share: the softer rubber at low speed touches more and seals more)"
                                 if sealed[0] else ""))
        alpha[liquid.name] = [r["alpha_predicted"] for r in rows]
        work[liquid.name] = {"ratio": liquid.work_ratio, "known": case.get("work_ratio") is not None,
                             "W_dry_mN_m": case.get("W_dry_mN_m"), "W_wet_mN_m": -case["S_mN_m"]}
        vd_max[liquid.name] = [r["dewetting_speed_max_m_s"] for r in rows]
        hr_min[liquid.name] = [r["h_rupture_min_m"] for r in rows]
        points += [{"liquid": liquid.name, "spreading_coefficient_mN_m": case["S_mN_m"],
                    "viscosity_Pa_s": liquid.viscosity_Pa_s, "molecule_m": liquid.molecule_m, **r} for r in rows]
        thin = [r for r in rows if r["patches_below_molecule"]]
        if thin:
            warnings.append(f"{liquid.name}: at {len(thin)} of {len(rows)} speeds ({thin[0]['speed_m_s']:.3g}-"
                            f"{thin[-1]['speed_m_s']:.3g} m/s) up to {max(r['patches_below_molecule'] for r in thin)} "
                            f"contact patches would rupture below one molecule (a_m = {liquid.molecule_m * 1e9:.2f} nm): "
                            "outside the continuum film model, h_r held at a_m")
        fast = [r for r in rows if r["patches_above_sound_speed"]]
        if fast:
            top = max(r["dewetting_speed_max_m_s"] for r in fast)
            warnings.append(f"{liquid.name}: dewetting speed up to {top:.3g} m/s exceeds the speed of sound in the "
                            f"liquid ({liquid.sound_speed_m_s:g} m/s) at {len(fast)} of {len(rows)} speeds: Eq. 113 is "
                            "outside its range there (the dry patch then spreads as fast as the film allows; alpha is "
                            "set by the rupture time)")
        held = [r for r in rows if r["patches_held_by_surfactant"]]
        if held:
            data_notes.append(f"{liquid.name}: its adsorbed surfactant film ({liquid.stable_film_m * 1e9:.2g} nm) is "
                              f"thicker than the rupture film in up to {max(r['patches_held_by_surfactant'] for r in held)} "
                              f"patches: those films do not rupture")
        if case.get("work_ratio") is None and liquid.spreading_N_m < 0:
            warnings.append(f"{liquid.name}: the dry work of adhesion is unknown (the spreading step needs the rubber's "
                            "and the substrate's total surface energies): alpha is the dry share alone, without the "
                            "work of separation under the liquid (W_wet / W_dry = 1 assumed: an upper bound when W_wet < W_dry)")
        elif case.get("work_ratio") is not None and case["work_ratio"] > 1.0:
            warnings.append(f"{liquid.name}: W_wet / W_dry = {case['work_ratio']:.3g} > 1 (-S = {-case['S_mN_m']:.4g} "
                            f"against W_dry = {case['W_dry_mN_m']:.4g} mN/m): a dry patch under the liquid adheres more "
                            "than in air; alpha may exceed 1")
        if liquid.sound_speed_m_s is None and liquid.spreading_N_m < 0:
            warnings.append(f"{liquid.name}: speed of sound unknown (liquid_table column sound_speed_m_s): v_d "
                            "not checked against it")
    outside = [x for x in v if not sets[0].speed_m_s * (1 - 1e-9) <= x <= max(s.speed_m_s for s in sets) * (1 + 1e-9)]
    if outside:
        warnings.append(f"{len(outside)} speeds ({', '.join(f'{x:.3g}' for x in outside)} m/s) outside the hysteresis "
                        f"step's solved speeds ({sets[0].speed_m_s:.3g}-{sets[-1].speed_m_s:.3g} m/s): the contact "
                        "patches of the nearest solved speed are used (contact times outside the computed range)")
    model_name = squeeze_out.MODEL_NAME + ("" if micro is None else "; " + squeeze_out.FRAME_NAME[params["micro_frame"]]) \
        + ("" if params["drainage"] == "none" or micro is None else
           "; x the texture's drained share within the block's passage (Lorenz & Persson squeeze-out through the roughness)")
    data = {"model": "squeeze_out", "model_name": model_name, "model_source": squeeze_out.MODEL_SOURCE,
            "speeds_m_s": [float(x) for x in v], "alpha_predicted": alpha, "work_of_separation": work,
            "dewetting_speed_m_s": vd_max,
            "h_min_m": hr_min, "points": points, "modulus_source": modulus_source, "patch_source": patch_source,
            "solved_speeds_m_s": [s.speed_m_s for s in sets], "geometry": geometry, "scales": micro_source,
            "start_film_m": h0, "hysteresis_step": inputs.results["hysteresis"].info.get("step"),
            "drainage": drainage_source,
            "summary": [{"liquid": r["liquid"], "speed_m_s": r["speed_m_s"], "alpha_predicted": r["alpha_predicted"]}
                        for r in points if any(math.isclose(r["speed_m_s"], x, rel_tol=1e-9) for x in speeds)],
            "notes": data_notes}
    # E'(f) is asked once per patch set and speed: say each of its warnings once
    return Result(data=data, tables={"squeeze_out": pd.DataFrame(points)}, warnings=list(dict.fromkeys(warnings)))


def dewetting(inputs: Inputs, params: dict) -> Result:
    scene = inputs.scene or {}
    warnings: list[str] = []
    speeds = [float(v) for v in (params.get("speeds") or [])]
    if not speeds or any(v <= 0 for v in speeds):
        raise InputError("dewetting: give positive sliding speeds (parameter speeds, m/s, or conditions.speeds_m_s)")
    if inputs.results.get("hysteresis") is not None:
        return _squeeze_out(inputs, params, speeds, warnings)
    if not 1.0 <= params["ellipticity"] <= 12.0:
        raise InputError("parameter ellipticity must be within 1-12 (the range Hamrock & Dowson computed)")
    wavelength, radius, notes = _substrate_geometry(params, scene)
    load = params.get("asperity_load")
    if load is None:
        load = params["pressure"] * wavelength ** 2
        notes.append(f"asperity load {load:.3g} N = pressure x wavelength^2")
    E_of, modulus_source = _modulus_function(inputs, params, warnings)
    cases = _liquid_cases(inputs, params)
    v = np.asarray(speeds, float)
    f = v / wavelength
    E = np.asarray(E_of(f), float)
    nu = params["poisson"]
    points, flags = [], {"hertz": 0, "regime": 0, "molecular": 0}
    for case in cases:
        eta, S = case["viscosity_Pa_s"], case["S_mN_m"] * 1e-3
        for vi, fi, Ei in zip(v, f, E):
            E_eff = effective_modulus(Ei, nu)
            film = hamrock_dowson_soft_min_film(eta, 0.5 * vi, E_eff, radius, load, params["ellipticity"])
            checks = {"hertz": film.contact_radius_m > MAX_CONTACT_RATIO * radius,
                      "regime": film.h_min_m > MAX_FILM_TO_APPROACH * film.approach_m,
                      "molecular": film.h_min_m < MIN_FILM_M}
            for k, bad in checks.items():
                flags[k] += int(bad)
            vd = S * S / (film.h_min_m * eta * Ei)
            points.append({"liquid": case["liquid"], "speed_m_s": float(vi), "frequency_Hz": float(fi),
                           "storage_modulus_Pa": float(Ei), "effective_modulus_Pa": float(E_eff),
                           "viscosity_Pa_s": eta, "spreading_coefficient_mN_m": case["S_mN_m"],
                           "h_min_m": film.h_min_m, "U": film.U, "W": film.W,
                           "contact_radius_m": film.contact_radius_m, "dewetting_speed_m_s": float(vd),
                           "dewetting_to_sliding": float(vd / vi), "within_validity": not any(checks.values())})
    n = len(points)
    if flags["hertz"]:
        warnings.append(f"{flags['hertz']} of {n} points: the Hertz contact radius exceeds {MAX_CONTACT_RATIO} R "
                        f"(load {load:.3g} N on R = {radius:g} m): beyond the small-strain contact Hamrock & Dowson assume")
    if flags["regime"]:
        warnings.append(f"{flags['regime']} of {n} points: h_min is more than {MAX_FILM_TO_APPROACH} of the elastic "
                        "approach: not the isoviscous-elastic regime (the rigid-isoviscous formula would apply)")
    if flags["molecular"]:
        warnings.append(f"{flags['molecular']} of {n} points: h_min below 1 nm: the film is thinner than a few "
                        "molecules, outside continuum lubrication; read v_d as an order of magnitude")
    table = pd.DataFrame(points)
    by_liquid = {c["liquid"]: table[table["liquid"] == c["liquid"]] for c in cases}
    data = {"film_formula": FILM_FORMULA, "speeds_m_s": list(map(float, v)), "frequency_Hz": list(map(float, f)),
            "storage_modulus_Pa": list(map(float, E)), "modulus_source": modulus_source,
            "wavelength_m": wavelength, "asperity_radius_m": radius, "asperity_load_N": float(load),
            "poisson": nu,
            "dewetting_speed_m_s": {k: g["dewetting_speed_m_s"].tolist() for k, g in by_liquid.items()},
            "h_min_m": {k: g["h_min_m"].tolist() for k, g in by_liquid.items()},
            "points": points, "notes": notes + ["no hysteresis result: Eq. 113 with the Hamrock-Dowson film only, "
                                                "no predicted alpha (give results = { hysteresis = ... })"],
            "model": "hamrock_dowson"}
    return Result(data=data, tables={"dewetting": table}, warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    t = pd.DataFrame(result.data["points"])
    if result.data.get("model") == "squeeze_out":
        fig, (ax, ax2) = new_figure(9.5, 3.8, ncols=2)
        for i, (name, g) in enumerate(t.groupby("liquid", sort=False)):
            ax.plot(g["speed_m_s"], g["alpha_predicted"], "o-", ms=3, color=f"C{i}", label=name)
            ax2.loglog(g["speed_m_s"], g["squeeze_time_min_s"], "-", color=f"C{i}", label=f"t_s min, {name}")
        first = t[t["liquid"] == t["liquid"].iloc[0]]
        ax2.loglog(first["speed_m_s"], first["contact_time_max_s"], "--", color="0.4", label="t_c = w/v, widest patch")
        ax2.loglog(first["speed_m_s"], first["contact_time_min_s"], ":", color="0.4", label="t_c, narrowest patch")
        if "crest_time_max_s" in first and not np.allclose(first["crest_time_max_s"], first["contact_time_max_s"]):
            # crests fixed on the substrate: the film is squeezed only while it crosses one (point 10)
            ax2.loglog(first["speed_m_s"], first["crest_time_max_s"], "-.", color="0.6", label="t_pass = 4 b/v, widest crest")
        ax.set_xscale("log")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("sliding speed v (m/s)")
        ax.set_ylabel("predicted dry-patch fraction α")
        ax.legend(fontsize=8)
        ax2.set_xlabel("sliding speed v (m/s)")
        ax2.set_ylabel("time (s)")
        ax2.legend(fontsize=7)
        return {"dewetting_alpha": fig}
    fig, ax = new_figure(5.8, 4.0)
    for i, (name, g) in enumerate(t.groupby("liquid", sort=False)):
        ax.loglog(g["speed_m_s"], g["dewetting_speed_m_s"], "o-", color=f"C{i}", label=f"v_d, {name}")
    v = np.asarray(result.data["speeds_m_s"])
    ax.loglog(v, v, "--", color="0.5", lw=0.8, label="v_d = v")
    ax.set_xlabel("sliding speed v (m/s)")
    ax.set_ylabel("dewetting speed v_d (m/s)")
    ax.legend(fontsize=8)
    return {"dewetting_speed": fig}


def report(result: Result) -> ReportSection:
    d = result.data
    if d.get("model") == "squeeze_out":
        html = (f"<p>Squeeze-out model ({d['model_name']}; sources: {d['model_source']}). Contact patches from the "
                f"{d['patch_source']} of step {d.get('hysteresis_step')}, solved at "
                f"{', '.join(f'{x:.3g}' for x in d['solved_speeds_m_s'])} m/s; E' from {d['modulus_source']}; "
                f"{d['geometry']} squeeze film; {d.get('scales')}; drainage of the texture: {d.get('drainage', 'none')}. "
                "Nothing here is fitted to a wet friction run.</p>")
        cols = ["liquid", "speed_m_s", "alpha_predicted", "patches", "micro_contact_share", "drained_share", "sealed_share",
                "dry_share_of_patch_area",
                "h_rupture_min_m", "squeeze_time_min_s",
                "squeeze_time_max_s", "contact_time_min_s", "contact_time_max_s", "crest_time_min_s",
                "crest_time_max_s", "dewetting_speed_max_m_s",
                "patches_below_molecule", "patches_above_sound_speed", "patches_held_by_surfactant",
                "within_solved_speeds"]
        return ReportSection(title="Squeeze-out and dewetting: predicted α", html=html,
                             figures=list(plot(result).items()),
                             tables=[("Predicted α with the squeeze-out diagnostics", pd.DataFrame(d["points"])[cols])],
                             order=63)
    html = (f"<p>Dewetting speed v_d = S²/(h_min η E') (Eq. 113) with {d['film_formula']}; E' from "
            f"{d['modulus_source']}, λ = {d['wavelength_m'] * 1e3:.3g} mm, R = {d['asperity_radius_m'] * 1e6:.3g} µm, "
            f"w = {d['asperity_load_N']:.3g} N per asperity. Points outside the formula's validity are marked "
            f"(column within_validity).</p>")
    table = pd.DataFrame(d["points"])[["liquid", "speed_m_s", "frequency_Hz", "storage_modulus_Pa", "h_min_m",
                                       "dewetting_speed_m_s", "dewetting_to_sliding", "within_validity"]]
    return ReportSection(title="Dewetting speed", html=html, figures=list(plot(result).items()),
                         tables=[("Dewetting speed against sliding speed", table)], order=63)


ANALYSIS = Analysis(
    name="dewetting",
    function=dewetting,
    version="13",
    description="squeeze-out, rupture and dewetting of the lubricant film per contact patch of a hysteresis "
                "solution: predicted alpha(v); without one, v_d = S^2/(h_min eta E') (Eq. 113, Hamrock-Dowson h_min)",
    uses=("spreading", "mastering", "prony", "hysteresis", "roughness"),
    # the measured spectrum below the sampling only where the step names it (the granite's):
    # the multi-indenter's step must not wait for, nor be keyed on, the granite profile
    named_only=("roughness",),
    parameters=(
        Parameter("speeds", None, "m/s", "sliding speeds", type="floats", scene="conditions.speeds_m_s"),
        Parameter("spreading_coefficient", None, "mN/m", "S (default: the spreading result, per liquid)"),
        Parameter("liquid", None, "", "only this liquid (or the name of the liquid for spreading_coefficient)",
                  type="str"),
        Parameter("viscosity", None, "Pa s", "liquid viscosity (default: liquid database / liquid_table)"),
        Parameter("liquid_table", None, "", "CSV of liquids with viscosity_Pa_s", type="path"),
        Parameter("storage_modulus", None, "Pa", "rubber storage Young's modulus (default: prony / mastering)"),
        Parameter("modulus", "shear", "", "what the master curve holds: shear (G', ARES) or young (E')",
                  type="str", choices=("shear", "young")),
        Parameter("poisson", 0.5, "", "rubber Poisson ratio (E = 2 (1 + nu) G)"),
        Parameter("temperature", None, "degC", "test temperature (shifts f by the mastering WLF law)",
                  scene="conditions.temperature_C"),
        Parameter("wavelength", None, "m", "asperity wavelength lambda (default: substrate profile)"),
        Parameter("asperity_radius", None, "m", "asperity tip radius R (default: substrate profile)"),
        Parameter("asperity_load", None, "N", "load per asperity (default: pressure x wavelength^2)"),
        Parameter("pressure", 0.26e6, "Pa", "nominal pressure", scene="conditions.pressure_Pa"),
        Parameter("ellipticity", 1.0, "", "contact ellipticity k (1: spherical tip)"),
        Parameter("points_per_decade", 4, "", "squeeze-out: speeds per decade between the given and solved speeds",
                  type="int"),
        Parameter("geometry", "disc", "", "squeeze-out: each contact patch drains as a disc (3-D asperity "
                  "contact, diameter = patch width) or a strip (plane strain)", type="str", choices=("disc", "strip")),
        Parameter("start_film", None, "m", "squeeze-out: film thickness entering a patch (default: flooded, "
                  "infinite)"),
        Parameter("micro_scale", None, "", "squeeze-out: a finer sine scale inside every contact patch that the "
                  "hysteresis solution left out (e.g. sine:wavelength=20e-6,amplitude=4e-6, the thesis' "
                  "multi-indenter micro wave); default: the finest scale of a scales=separate hysteresis step, "
                  "else the multi-indenter's stated micro wave, else (measured profile) a roughness result's "
                  "self-affine band",
                  type="str"),
        Parameter("drainage", "none", "", "squeeze-out: rough = the substrate's texture drains through its "
                  "channels while under the block (labfric.models.squeeze_rough, Lorenz & Persson 2010): only the "
                  "drained share of the dry contact can dry; none = the texture drains at once", type="str",
                  choices=("none", "rough")),
        Parameter("block_length", None, "m", "squeeze-out, drainage = rough: the block's length in the sliding "
                  "direction (the substrate's texture stays under it for block_length / v)"),
        Parameter("block_width", None, "m", "squeeze-out, drainage = rough: the block's width across the sliding "
                  "direction (grooves sealed across the sliding direction drain along it)"),
        Parameter("micro_frame", "substrate", "", "squeeze-out with a finer scale: where its crests are. "
                  "substrate = fixed in the substrate frame, the rubber streams over them (the multi-indenter's "
                  "micro wave, a measured band; labfric.models.squeeze_out point 10); rubber = they travel with "
                  "the rubber through the macro patch (a rough rubber on a smooth substrate; the model before "
                  "dewetting v13)", type="str", choices=squeeze_out.FRAMES),
        Parameter("micro_cutoff", None, "m", "squeeze-out with a roughness result: the shortest wavelength the "
                  "measured self-affine spectrum is extended to (default 0.5e-6, the profilometer's lateral "
                  "resolution, physics.md section 7)"),
    ),
    plot=plot,
    report=report,
    # alpha (always within [0, 1]) leads the summary; v_d can be far outside Eq. 113's range and stays in
    # the table with its validity columns, never bold
    headline=(Headline("summary[].alpha_predicted", "predicted dry-patch fraction α", unit="",
                       over="liquid,speed_m_s"),),
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
