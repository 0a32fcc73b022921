"""Time-temperature superposition (``labfric.models.tts``): run time against error of the shift models.

Synthetic truth (issue 4): the thesis' H-CB40 Prony series (Table 18), shifted with the H-CB80 WLF
constants of Table 8 (C1 = 5.61, C2 = 80.42 K at T_ref = 20 degC), 18 isotherms from -40 to
62 degC by 6 K, 28 frequencies log-spaced from 0.1 to 100 Hz, 1 % multiplicative log-normal noise
on G' and G'' independently; without vertical shifts, and with separate Arrhenius vertical shifts
(Table 9, H-CB80: E_a' = 3.92, E_a'' = 6.86 kJ/mol; the isotherm at T is the master curve divided
by b_T, CLI-contract convention). The two coldest isotherms do not overlap their neighbours
(WLF puts them 5 and 3.2 decades apart with 3-decade windows).

Real data, when ``../shared/reference/real_exports`` lies beside the repository (it is not part of
labfric): its ARES-G2 TRIOS export and, when the Eplexor reader is installed, the Eplexor export with the vendor's shift list.

Times are the best wall time of a few runs on this machine, and the process CPU time of the best
run (the machine may be shared); the issue's targets are C1, C2 within 1 %, rms log a_T error
below 0.01 decades, E_a within 5 % and under 0.15 s for 18 x 28 points.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from labfric.bench import Table
from labfric.models.tts import fit_moduli, moduli_isotherms
from labfric.models.viscoelastic import PronySeries, arrhenius_log10_bT, wlf_log10_aT

TRUTH = {"compound": "H-CB40", "C1": 5.61, "C2": 80.42, "Tref_C": 20.0,
         "Ea_storage_J_mol": 3.92e3, "Ea_loss_J_mol": 6.86e3, "noise": 0.01}
TEMPERATURES_C = np.arange(-40.0, 62.0 + 0.1, 6.0)
FREQUENCIES_HZ = np.logspace(-1, 2, 28)

#: (label, shift_model, vertical_shift, fit_on, further fit_moduli keywords)
METHODS = (
    ("free a_T, no b_T", "free", "none", "moduli", {}),
    ("free a_T, free b_T', b_T''", "free", "separate", "moduli", {}),
    ("free a_T, Arrhenius b_T', b_T''", "free+arrhenius", "separate", "moduli", {}),
    ("WLF, free b_T', b_T''", "wlf", "separate", "moduli", {}),
    ("WLF + Arrhenius b_T', b_T''", "wlf+arrhenius", "separate", "moduli", {}),
    ("WLF, no b_T", "wlf", "none", "moduli", {}),
    ("WLF, one common b_T", "wlf", "common", "moduli", {}),
    ("free a_T, one common b_T", "free", "common", "moduli", {}),
    ("a_T from tan d, then Arrhenius b_T", "wlf+arrhenius", "separate", "tan_delta", {}),
    # the free-b_T null space (a smooth a_T drift traded against E_a) closed by a stiffer prior
    # that b_T is straight in 1/T; and the real-data options (robust fit, upturn screen)
    ("free a_T, free b_T, vertical_smoothing=10", "free", "separate", "moduli", {"vertical_smoothing": 10.0}),
    ("free a_T, free b_T, huber + upturn screen", "free", "separate", "moduli",
     {"robust": "huber", "screen_upturn": True}),
)

# the real exports are not part of labfric: ../shared/reference/real_exports beside the repository
REAL_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "real_exports"


def synthetic(vertical: bool, seed: int):
    """Isotherm arrays (temperatures, frequencies, G', G'') of the truth above."""
    rng = np.random.default_rng(seed)
    prony = PronySeries.from_table18(TRUTH["compound"])
    freqs, storage, loss = [], [], []
    for T in TEMPERATURES_C:
        omega = 2 * np.pi * FREQUENCIES_HZ * 10.0 ** wlf_log10_aT(T, TRUTH["C1"], TRUTH["C2"], TRUTH["Tref_C"])
        bs = arrhenius_log10_bT(T, TRUTH["Ea_storage_J_mol"], TRUTH["Tref_C"]) if vertical else 0.0
        bl = arrhenius_log10_bT(T, TRUTH["Ea_loss_J_mol"], TRUTH["Tref_C"]) if vertical else 0.0
        noise = TRUTH["noise"]
        freqs.append(FREQUENCIES_HZ)
        storage.append(prony.storage(omega) / 10.0 ** bs * np.exp(noise * rng.standard_normal(omega.size)))
        loss.append(prony.loss(omega) / 10.0 ** bl * np.exp(noise * rng.standard_normal(omega.size)))
    return TEMPERATURES_C, freqs, storage, loss


def _timed(fn, repeat):
    best, out, cpu = float("inf"), None, float("nan")
    for _ in range(max(1, repeat)):
        c0, t0 = time.process_time(), time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t0
        if wall < best:
            best, cpu = wall, time.process_time() - c0
    return out, best, cpu


def _pct(value, truth):
    return None if value is None else 100.0 * (value - truth) / truth


def synthetic_table(quick: bool) -> Table:
    seeds = (1,) if quick else (1, 2, 3)
    repeat = 1 if quick else 3
    table = Table(
        title="mastering: synthetic H-CB40 spectrum, WLF 5.61 / 80.42 K at 20 degC, 18 isotherms x 28 "
              "frequencies, 1 % noise (mean over noise seeds; time = best wall / its CPU)",
        columns=["truth b_T", "method", "wall_s", "cpu_s", "C1", "C1_err_%", "C2", "C2_err_%",
                 "aT_rms_dec", "aT_max_dec", "Ea'_err_%", "Ea''_err_%", "resid_dec", "iters"])
    # warm-up: the first fit imports scipy's interpolation and special functions
    fit_moduli(moduli_isotherms(*synthetic(False, 0)), shift_model="wlf+arrhenius")
    for vertical in (False, True):
        data = {seed: synthetic(vertical, seed) for seed in seeds}
        for label, model, vshift, fit_on, extra in METHODS:
            if quick and label not in ("free a_T, no b_T", "free a_T, free b_T', b_T''",
                                       "WLF + Arrhenius b_T', b_T''", "WLF, one common b_T"):
                continue
            rows = []
            for seed in seeds:
                isotherms = moduli_isotherms(*data[seed])
                fit, wall, cpu = _timed(lambda: fit_moduli(isotherms, reference_temperature_C=TRUTH["Tref_C"],
                                                           shift_model=model, vertical_shift=vshift,
                                                           fit_on=fit_on, **extra), repeat)
                err = fit.log10_aT - wlf_log10_aT(fit.temperatures_C, TRUTH["C1"], TRUTH["C2"], TRUTH["Tref_C"])
                Ea = {g: fit.activation_energy.get(g, (None,))[0] for g in ("storage", "loss", "common")}
                Es = Ea["storage"] if Ea["storage"] is not None else Ea["common"]
                El = Ea["loss"] if Ea["loss"] is not None else Ea["common"]
                truth_s = TRUTH["Ea_storage_J_mol"] if vertical else None
                truth_l = TRUTH["Ea_loss_J_mol"] if vertical else None
                rows.append([wall, cpu, fit.wlf[0], fit.wlf[1], float(np.sqrt(np.mean(err ** 2))),
                             float(np.abs(err).max()),
                             _pct(Es, truth_s) if (vertical and Es is not None) else None,
                             _pct(El, truth_l) if (vertical and El is not None) else None,
                             float(np.mean(list(fit.residual_rms.values()))), fit.iterations])

            def mean(k):
                vals = [r[k] for r in rows if r[k] is not None]
                return float(np.mean(vals)) if vals else None

            C1, C2 = mean(2), mean(3)
            table.add("Arrhenius" if vertical else "none", label, min(r[0] for r in rows),
                      rows[int(np.argmin([r[0] for r in rows]))][1], C1, _pct(C1, TRUTH["C1"]), C2,
                      _pct(C2, TRUTH["C2"]), mean(4), max(r[5] for r in rows), mean(6), mean(7), mean(8),
                      int(round(mean(9))))
    # the targets, for the method the task is about (WLF and Arrhenius in the solve, Arrhenius truth)
    target_rows = [r for r in table.rows if r[0] == "Arrhenius" and r[1] == "WLF + Arrhenius b_T', b_T''"]
    for r in target_rows:
        table.target("WLF + Arrhenius: C1, C2 within 1 %, a_T rms < 0.01 decades, E_a within 5 %, under 0.15 s",
                     abs(r[5]) < 1 and abs(r[7]) < 1 and r[8] < 0.01 and all(e is not None and abs(e) < 5
                                                                          for e in (r[10], r[11])) and r[2] < 0.15,
                     f"C1 {r[5]:+.2f} %, C2 {r[7]:+.2f} %, a_T {r[8]:.4f} dec, E_a {r[10]:+.1f}/{r[11]:+.1f} %, "
                     f"{r[2]:.3f} s")
    table.notes += [
        "targets: C1, C2 within 1 %, aT rms < 0.01 decades, E_a within 5 %, < 0.15 s",
        "reference, quoted from the task (not run here): RepTate aT 0.006 dec rms in 0.15 s, but with "
        "one vertical shift for G' and G'' C1 = 9.06 instead of 5.61 when b_T' != b_T''; "
        "mastercurves 0.2.3 aT 0.024 dec rms in 2 s",
        "free a_T: the two coldest isotherms have no overlap; their a_T come from power-law "
        "continuation of the master curve across the gap",
        "free a_T with free b_T', b_T'': 0.015-0.017 dec rms, above the 0.01 target. The limit is "
        "identifiability, not convergence: where the curves are near power laws a smooth drift of a_T "
        "along the chain is matched by b_T straight in 1/T (another E_a), which the vertical-smoothing "
        "prior (second differences in 1/T) leaves free by design. Arrhenius b_T (in the solve) or a "
        "10x stiffer prior (vertical_smoothing=10) closes it (0.009-0.010 dec); WLF a_T meet it too",
        "E_a for free b_T is fitted to the free shifts afterwards; 'a_T from tan d' is the thesis' "
        "two-step procedure, biased when b_T' != b_T'' (tan d is then shifted vertically too)",
    ]
    return table


def _real_ares_table(quick: bool) -> Table | None:
    path = REAL_DIR / "ares_g2_trios_tts_frequency_sweeps.txt"
    if not path.is_file():
        return None
    import warnings

    from labfric.registry import build_registry

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry(entry_points=False)
    try:
        ms = reg.read(path)
    except Exception:
        return None
    args = ([m.metadata["temperature_C"] for m in ms], [m.data["frequency_Hz"] for m in ms],
            [m.data["storage_modulus_Pa"] for m in ms], [m.data["loss_modulus_Pa"] for m in ms])
    table = Table(title=f"mastering: real ARES-G2 export ({len(ms)} isotherms, "
                        f"{min(args[0]):.0f}..{max(args[0]):.0f} degC), T_ref = 20 degC",
                  columns=["method", "wall_s", "cpu_s", "C1", "C1_ci95", "C2", "C2_ci95", "WLF_rms_dec",
                           "resid_G'_dec", "resid_G''_dec", "aT_monotone", "converged", "iters"])
    methods = METHODS[:5] if not quick else METHODS[1:2]
    for label, model, vshift, fit_on, _ in methods:
        isotherms = moduli_isotherms(*args)
        fit, wall, cpu = _timed(lambda: fit_moduli(isotherms, reference_temperature_C=20.0, shift_model=model,
                                                   vertical_shift=vshift, fit_on=fit_on), 1 if quick else 3)
        ci = fit.wlf_ci95() or (None, None)
        wlf_rms = fit.wlf_rms
        table.add(label, wall, cpu, fit.wlf[0], ci[0], fit.wlf[1], ci[1], wlf_rms,
                  fit.residual_rms["storage"], fit.residual_rms["loss"],
                  bool(np.all(np.diff(fit.log10_aT) < 0)), fit.converged, fit.iterations)
    table.notes.append("WLF_rms_dec: rms of the fitted log a_T about the WLF law (0 when WLF is in the "
                       "solve); the data span 190 K, beyond WLF's Tg..Tg+100 K range")
    return table


def _eplexor_paths():
    """(raw, master) real Eplexor exports of the shared reference folder, or (None, None)."""
    raw, master = REAL_DIR / "freq_Eplexor_raw.xls", REAL_DIR / "freq_Eplexor_master.xls"
    return (raw, master) if raw.is_file() and master.is_file() else (None, None)


def _real_eplexor_table(quick: bool) -> Table | None:
    """The real Eplexor sweeps and the Eplexor software's own master curve, through the
    mastering analysis (defaults unless stated), each compared with the vendor's shift list."""
    raw, master = _eplexor_paths()
    if raw is None:
        return None
    import warnings

    from labfric.analysis import Inputs
    from labfric.plugins.mastering import MASTERING, mastering
    from labfric.registry import build_registry

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry(entry_points=False)
    if "eplexor" not in reg.readers:
        return None
    try:
        sweeps, vendor_master = reg.read(raw), reg.read(master)
    except Exception:
        return None
    table = Table(title="mastering: real Eplexor export (tension, 21 isotherms -50..100 degC, 0.1-100 Hz), "
                        "T_ref = 25 degC (the vendor's), against the Eplexor software's shift list",
                  columns=["data", "method", "wall_s", "C1", "C2", "resid_E'_dec", "resid_E''_dec",
                           "aT_monotone", "aT_rms_vs_vendor_dec", "aT_max_vs_vendor_dec", "converged", "iters"])
    default = "default (free a_T, free b_T', b_T'', upturn screen)"
    runs = [
        ("raw sweeps + vendor master", sweeps + vendor_master, default, {}),
        ("raw sweeps + vendor master", sweeps + vendor_master, "no upturn screen", {"screen_upturn": False}),
        ("raw sweeps + vendor master", sweeps + vendor_master, "upturn screen + huber", {"robust": "huber"}),
        ("raw sweeps + vendor master", sweeps + vendor_master, "WLF + Arrhenius", {"shift_model": "wlf+arrhenius"}),
        ("raw sweeps + vendor master", sweeps + vendor_master, "E' only, no b_T (vendor-like)",
         {"fit_on": "storage", "vertical_shift": "none"}),
        ("vendor's isotherms (split back)", vendor_master, default, {}),
        ("vendor's isotherms (split back)", vendor_master, "E' only, no b_T (vendor-like)",
         {"fit_on": "storage", "vertical_shift": "none"}),
        ("vendor's isotherms (split back)", vendor_master, "tan d only",
         {"fit_on": "tan_delta", "vertical_shift": "none"}),
    ]
    if quick:
        runs = runs[:1] + runs[5:7]
    for data_label, ms, label, kw in runs:
        res, wall, _ = _timed(lambda: mastering(Inputs(measurements=ms), MASTERING.resolve_parameters(kw)), 1)
        d = res.data
        vc = d.get("vendor_comparison") or {}
        aT = np.array([row["log10_aT"] for row in d["shifts"]])
        table.add(data_label, label, wall, d["wlf"]["C1"], d["wlf"]["C2"], d["residual_rms_log10"]["storage"],
                  d["residual_rms_log10"]["loss"], bool(np.all(np.diff(aT) < 0)),
                  vc.get("log10_aT_rms_difference"), vc.get("log10_aT_max_abs_difference"), d["converged"],
                  d["iterations"])
    vendor = next((m.metadata.get("vendor_shifts") for m in vendor_master if m.metadata.get("vendor_shifts")), {})
    vendor_wlf = vendor.get("wlf") or {}
    table.notes += [
        f"vendor (Eplexor software): WLF C1 = {vendor_wlf.get('C1')}, C2 = {vendor_wlf.get('C2')} K at 25 degC; "
        "its log a_T are multiples of 0.06 decades",
        "the vendor master curve is another test of another specimen (2019-05-21 vs 2019-04-29): its E'' at "
        "1 Hz peaks at -35 degC, the raw sweeps' at +47 degC (82 K apart); its shift list cannot describe "
        "the raw sweeps (4.2 decades rms is the specimens' difference, not the method's)",
        "vendor's isotherms: its master curve's points in measuring order divided by its a_T (every block "
        "returns to 0.1..100 Hz); E'-only horizontal shifting reproduces its list to ~0.25 dec; E'' and "
        "tan d want ~25 % smaller shifts (thermorheologically complex), hence ~1 dec for the joint fit",
        "resid: plain rms misfit of the shifted isotherms about the common master curve (decades); "
        "screened points are not in it",
    ]
    return table


def run(quick: bool = False) -> list[Table]:
    tables = [synthetic_table(quick)]
    for make in (_real_ares_table, _real_eplexor_table):
        t = make(quick)
        if t is not None:
            tables.append(t)
    return tables
