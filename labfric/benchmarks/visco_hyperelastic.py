"""Benchmark: Yeoh fit of synthetic multi-hysteresis tests in three modes (the ``hyperelastic`` analysis).

Truth: the Yeoh constants of Table 10 (H-CB40 unless stated). Each mode is a multi-hysteresis test
with the amplitude steps of Table 7 and 5 cycles per step; in every cycle the loading branch lies
above and the unloading branch below the truth by the same amount,
    P_load/unload(e) = f_c [P_truth(e) +/- h P_truth(e_peak) sin(pi e / e_peak)],  h = 0.08,
so the middle line is the truth; Mullins softening makes the first cycles of a step softer,
f_c = 1 - 0.15 exp(-1.5 (c - 1)) (f_5 = 0.99963); gaussian noise of ``noise`` times the step's
peak stress is added. The analysis must pick the 5th cycle, average the branches and fit all
modes at once. Reported: C10 error, the stress error of the fitted model against the truth over
each mode's fitted range, and the run time of the whole analysis (data preparation + fit).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from labfric.bench import Table, timed
from labfric.data import read_table

HYSTERESIS = 0.08
MULLINS = 0.15
CYCLES_PER_STEP = 5
POINTS_PER_BRANCH = 80
#: crosshead speed of Table 7 over an assumed gauge length (only the time column depends on it)
GAUGE_LENGTH_M = {"uniaxial": 0.020, "pure_shear": 0.010, "equibiaxial": 0.030}


def yeoh_truth(mode: str, strain, C10: float, C20: float, C30: float):
    """Nominal stress (Pa) of the Yeoh model, written out from the thesis' Table 3."""
    lam = 1.0 + np.asarray(strain, dtype=float)
    if mode == "uniaxial":
        I1, front = lam ** 2 + 2.0 / lam, lam - lam ** -2
    elif mode == "pure_shear":
        I1, front = lam ** 2 + lam ** -2 + 1.0, lam - lam ** -3
    else:
        I1, front = 2.0 * lam ** 2 + lam ** -4, lam - lam ** -5
    x = I1 - 3.0
    return 2.0 * (C10 + 2.0 * C20 * x + 3.0 * C30 * x ** 2) * front


def amplitudes(mode: str) -> list[float]:
    t = read_table("quasistatic_amplitudes_table7.csv")
    row = t[t["mode"] == mode].iloc[0]
    return [float(row[f"amp{i}_percent"]) / 100.0 for i in range(1, 7)]


def multi_hysteresis(mode: str, C: dict, rng=None, noise: float = 0.0) -> pd.DataFrame:
    """time_s, strain, stress_Pa, cycle (numbered through the test) of a synthetic multi-hysteresis test."""
    t = read_table("quasistatic_amplitudes_table7.csv")
    speed = float(t.loc[t["mode"] == mode, "crosshead_mm_per_min"].iloc[0]) / 1000.0 / 60.0
    rate = speed / GAUGE_LENGTH_M[mode]
    rows, cycle, clock = [], 0, 0.0
    for peak in amplitudes(mode):
        peak_stress = float(yeoh_truth(mode, peak, C["C10"], C["C20"], C["C30"]))
        for c in range(1, CYCLES_PER_STEP + 1):
            cycle += 1
            soft = 1.0 - MULLINS * np.exp(-1.5 * (c - 1))
            up = np.linspace(0.0, peak, POINTS_PER_BRANCH)
            down = up[::-1][1:]
            for branch, sign in ((up, 1.0), (down, -1.0)):
                base = yeoh_truth(mode, branch, C["C10"], C["C20"], C["C30"])
                loop = HYSTERESIS * peak_stress * np.sin(np.pi * branch / peak)
                stress = soft * (base + sign * loop)
                if noise and rng is not None:
                    stress = stress + noise * peak_stress * rng.standard_normal(branch.size)
                times = clock + np.abs(branch - branch[0]) / rate
                clock = float(times[-1]) + (peak / POINTS_PER_BRANCH) / rate
                rows.append(pd.DataFrame({"time_s": times, "strain": branch, "stress_Pa": stress,
                                          "cycle": cycle}))
    return pd.concat(rows, ignore_index=True)


def measurements(C: dict, modes=("uniaxial", "pure_shear", "equibiaxial"), rng=None, noise: float = 0.0):
    from labfric.measurement import Measurement

    return [Measurement(kind="quasistatic.stress_strain", data=multi_hysteresis(m, C, rng, noise),
                        metadata={"mode": m}) for m in modes]


def table10(compound: str) -> dict:
    y = read_table("yeoh_table10.csv")
    row = y[y["compound"] == compound].iloc[0]
    return {k: float(row[f"{k}_MPa"]) * 1e6 for k in ("C10", "C20", "C30")}


def run(quick: bool = False) -> list[Table]:
    from labfric.analysis import Inputs
    from labfric.plugins.hyperelastic import ANALYSIS

    table = Table("hyperelastic: Yeoh from synthetic multi-hysteresis tests (Table 10 truth, Table 7 amplitudes, "
                  "5th cycle middle line, up to 60 % strain)",
                  ["compound", "modes", "noise", "time_ms", "C10_err_%", "C20_err_%", "C30_err_%",
                   "stress_err_max_%"])
    cases = [("H-CB40", ("uniaxial", "pure_shear", "equibiaxial"), 0.0),
             ("H-CB40", ("uniaxial", "pure_shear", "equibiaxial"), 0.003)]
    if not quick:
        cases += [("L-CB40", ("uniaxial", "pure_shear", "equibiaxial"), 0.003),
                  ("H-CB80", ("uniaxial", "pure_shear", "equibiaxial"), 0.003),
                  ("H-CB40", ("uniaxial",), 0.003)]
    for compound, modes, noise in cases:
        C = table10(compound)
        ms = measurements(C, modes, np.random.default_rng(7), noise)
        params = ANALYSIS.resolve_parameters({})
        result, seconds = timed(lambda: ANALYSIS.function(Inputs(measurements=ms), params), repeat=3)
        d = result.data
        worst = 0.0
        for mode in modes:
            lo, hi = d["fitted_strain_range"][mode]
            e = np.linspace(lo, hi, 200)
            fitted = yeoh_truth(mode, e, d["C10_Pa"], d["C20_Pa"], d["C30_Pa"])
            truth = yeoh_truth(mode, e, C["C10"], C["C20"], C["C30"])
            worst = max(worst, float(np.max(np.abs(fitted / truth - 1.0))))
        table.add(compound, "+".join(m[:2] for m in modes), noise, 1e3 * seconds,
                  100 * (d["C10_Pa"] / C["C10"] - 1), 100 * (d["C20_Pa"] / C["C20"] - 1),
                  100 * (d["C30_Pa"] / C["C30"] - 1), 100 * worst)
    three = [r for r in table.rows if r[0] == "H-CB40" and r[1].count("+") == 2]
    table.target("three modes, H-CB40: C10 within 1 %, stress within 0.5 % over the fitted range, under 50 ms",
                 all(abs(r[4]) < 1 and r[7] < 0.5 and r[3] < 50 for r in three) if three else None,
                 "; ".join(f"noise {r[2]}: C10 {r[4]:+.2f} %, stress {r[7]:.2f} %, {r[3]:.0f} ms" for r in three))
    table.notes.append("noise: gaussian, times the step's peak stress; hysteresis +/-8 % of the peak stress, "
                       "Mullins: first cycle 15 % softer, 5th cycle 0.04 % softer than the truth")
    return [table]
