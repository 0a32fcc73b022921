"""Benchmark: Prony series fits and interconversion (``labfric.models.prony_fit``).

Truth: the thesis' Table 18 series (G0 = 2 C10 / g_inf, C10 of Table 10), evaluated exactly over
15 decades, 10 points per decade: G'(f), G''(f) for f = 1e-7 .. 1e8 Hz, and G(t) for
t = 1e-9 .. 1e6 s. Errors are |model / truth - 1| (against the noise-free truth also when the fit
saw noisy data). Interconversion: G(t) of a frequency-domain fit over t = 1/omega of the data
window, and G', G'' of a time-domain fit over omega = 1/t of the data window, both against the
truth's own exact curves.
"""

from __future__ import annotations

import math

import numpy as np

from labfric.bench import Table, timed
from labfric.models.prony_fit import ModulusData, evaluate, fit_prony
from labfric.models.viscoelastic import PronySeries

FREQUENCY_HZ = np.logspace(-7, 8, 151)
TIME_S = np.logspace(-9, 6, 151)


def _errors(model, truth):
    e = np.abs(np.asarray(model) / np.asarray(truth) - 1.0)
    return 100.0 * float(e.mean()), 100.0 * float(e.max())


def frequency_data(truth: PronySeries, noise: float = 0.0, rng=None) -> ModulusData:
    w = 2 * math.pi * FREQUENCY_HZ
    Gp, Gpp = truth.storage(w), truth.loss(w)
    if noise:
        Gp = Gp * (1 + noise * rng.standard_normal(w.size))
        Gpp = Gpp * (1 + noise * rng.standard_normal(w.size))
    return ModulusData.frequency(FREQUENCY_HZ, Gp, Gpp)


def time_data(truth: PronySeries, noise: float = 0.0, rng=None) -> ModulusData:
    G = truth.relaxation(TIME_S)
    if noise:
        G = G * (1 + noise * rng.standard_normal(G.size))
    return ModulusData.time(TIME_S, G)


def run(quick: bool = False) -> list[Table]:
    repeat = 1 if quick else 3
    w = 2 * math.pi * FREQUENCY_HZ
    fits = Table("prony: frequency-domain fit of G' and G'' together, 15 decades (Table 18 truth)",
                 ["compound", "noise", "method", "n_terms", "time_ms", "Gp_mean_%", "Gp_max_%", "Gpp_mean_%",
                  "Gpp_max_%"])
    compounds = ["H-CB40"] if quick else ["H-CB40", "L-CB40", "H-CB80", "L-CB80"]
    for compound in compounds:
        truth = PronySeries.from_table18(compound)
        for noise in ([0.0] if quick else [0.0, 0.005]):
            data = frequency_data(truth, noise, np.random.default_rng(11))
            methods = [("NNLS, fixed log grid", dict(n_terms=25, refine=False)),
                       ("NNLS + variable projection", dict(n_terms=25)),
                       ("auto (target 0.5 % rms)", dict())]
            for label, kwargs in methods:
                fit, seconds = timed(lambda: fit_prony(data, **kwargs), repeat=repeat)
                fits.add(compound, noise, label, fit.n_terms, 1e3 * seconds,
                         *_errors(fit.series.storage(w), truth.storage(w)),
                         *_errors(fit.series.loss(w), truth.loss(w)))
    best = [r for r in fits.rows if r[0] == "H-CB40" and r[1] == 0.0 and r[3] == 25]
    fits.target("H-CB40, 25 terms, noise 0: mean < 0.2 %, max < 1 % on G' and G'', under 50 ms",
                any(r[5] < 0.2 and r[6] < 1 and r[7] < 0.2 and r[8] < 1 and r[4] < 50 for r in best) if best else None,
                "; ".join(f"{r[2]}: {r[5]:.2f}/{r[6]:.2f} %, {r[7]:.2f}/{r[8]:.2f} %, {r[4]:.0f} ms" for r in best))
    fits.notes.append("reported in the task brief, not measured here: RepTate 0.21 %/0.43 % mean (max 0.8 %/2 %) "
                      "in 1.2 s; pyvisco's default off by 44 % on G''")
    fits.notes.append("noise: multiplicative gaussian on the data; errors against the noise-free truth")

    inter = Table("prony: interconversion through the fitted series (H-CB40, 15 decades)",
                  ["fit_domain", "noise", "n_terms", "time_ms", "fit_rms_%", "converted", "mean_%", "max_%"])
    truth = PronySeries.from_table18("H-CB40")
    t_window = 1.0 / w[::-1]
    w_window = 1.0 / TIME_S[::-1]
    for noise in ([0.0] if quick else [0.0, 0.002]):
        rng = np.random.default_rng(5)
        for n_terms in (25, 30):
            data = frequency_data(truth, noise, rng)
            fit, seconds = timed(lambda: fit_prony(data, n_terms=n_terms), repeat=repeat)
            inter.add("frequency", noise, fit.n_terms, 1e3 * seconds, 100 * fit.worst_rms, "G(t)",
                      *_errors(evaluate("relaxation", t_window, fit.series), truth.relaxation(t_window)))
            data = time_data(truth, noise, rng)
            fit, seconds = timed(lambda: fit_prony(data, n_terms=n_terms), repeat=repeat)
            for name in ("storage", "loss"):
                inter.add("time", noise, fit.n_terms, 1e3 * seconds, 100 * fit.worst_rms,
                          "G'" if name == "storage" else "G''",
                          *_errors(evaluate(name, w_window, fit.series),
                                   truth.storage(w_window) if name == "storage" else truth.loss(w_window)))
    clean = [r for r in inter.rows if r[1] == 0.0]
    inter.target("interconverted G(t) and G', G'' within 2 % max over the data window (noise 0)",
                 all(r[7] < 2 for r in clean) if clean else None,
                 f"worst {max(r[7] for r in clean):.2f} %" if clean else "not run")
    inter.notes.append("reported in the task brief, not measured here: time-domain fit converted to G', G'' "
                       "off by up to 92 % (pyvisco) and 1206 % (RepTate)")
    inter.notes.append("G'' from G(t) is ill-conditioned where tan(delta) is small (low frequencies): "
                       "G(t) noise of 0.2 % shows up there many times larger")

    extremes = Table("prony: extreme spectra (Table 18) evaluated and refitted, 15 decades",
                     ["compound", "tau_min_s", "tau_max_s", "g_inf_truth", "g_inf_fit", "finite", "Gpp_max_%"])
    for compound in (["L-CB40", "H-CB80"]):
        truth = PronySeries.from_table18(compound)
        fit = fit_prony(frequency_data(truth), n_terms=25)
        values = np.concatenate([fit.series.storage(w), fit.series.loss(w), fit.series.relaxation(TIME_S)])
        extremes.add(compound, min(truth.tau), max(truth.tau), truth.g_inf, fit.series.g_inf,
                     bool(np.all(np.isfinite(values))), _errors(fit.series.loss(w), truth.loss(w))[1])
    extremes.notes.append("L-CB40: G_inf = 1.4 MPa is 1e-9 of G0 and hidden below G' in this window; "
                          "H-CB80: tau up to 2.7e17 s, far beyond any data window")
    return [fits, inter, extremes]
