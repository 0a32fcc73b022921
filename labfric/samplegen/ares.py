"""ARES sample files in the three dialects of ``instrument_formats.md`` (synthetic; the real ARES-G2
export stays in the shared reference folder ``../shared/reference/real_exports/``, never copied here).

Truth (what tests compare with):
* material: the thesis' H-CB40 -- Prony series of Table 18 with G0 = 2 C10 / g_inf (C10 of Table 10),
  at the reference temperature 20 degC;
* horizontal shift: WLF of Table 8 for H-CB40, C1 = 4.87, C2 = 70.25 degC at Tref = 20 degC;
* vertical shifts: Arrhenius, b_T = exp[(Ea/R)(1/Tref - 1/T)] with Table 9's Ea' = 2.34 kJ/mol on G'
  and Ea'' = 5.39 kJ/mol on G'' (CLI contract convention: the isotherm moved to a_T f and multiplied
  by b_T lies on the master curve, so the moduli at T are G(a_T omega) / b_T and fall with T);
* strain sweeps: Payne effect by the Kraus model, G'(g) = G'_inf + (G'_0 - G'_inf) / (1 + (g/g_c)^(2m))
  with G'_0/G'_inf = 3, g_c = 0.02, m = 0.6, and G''(g) = G''_inf + dG'' (g/g_c)^m / (1 + (g/g_c)^(2m)),
  scaled to the linear moduli at the sweep's temperature and 1 Hz;
* noise: 0.5 % multiplicative, independent on G' and G'' (normal, sigma = 0.005); the temperature
  channel scatters by 0.05 K around the set point; the files print 6 significant digits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from labfric.models.viscoelastic import PronySeries, arrhenius_log10_bT, wlf_log10_aT

COMPOUND = "H-CB40"
WLF = {"C1": 4.87, "C2": 70.25, "Tref_C": 20.0}
EA_J_MOL = {"storage": 2.34e3, "loss": 5.39e3}
NOISE = 0.005
KRAUS = {"ratio": 3.0, "gamma_c": 0.02, "m": 0.6}

# WLF H-CB40 is singular at Tref - C2 = -50.25 degC, and below -20 degC the shifted data leave the
# Table 18 spectrum (shortest tau 7e-8 s): the sweeps stay at or above -24 degC (Tg about -23 degC)
LIMS_TEMPERATURES_C = [60.0, 50.0, 40.0, 30.0, 20.0, 10.0, 0.0, -5.0, -10.0, -15.0, -20.0]
LIMS_FREQUENCIES_HZ = np.round(np.logspace(-1, 1.30103, 12), 6)  # 0.1 .. 20 Hz, 5 per decade
LIMS_STRAIN = 0.025
SHORT_TEMPERATURES_C = [0.0, 20.0, 40.0]
STRAIN_SWEEP_TEMPERATURES_C = [20.0, 60.0]
STRAIN_AMPLITUDES = np.round(np.logspace(-3, -1, 11), 6)  # 0.1 % .. 10 %
TEMPERATURE_SWEEP_C = np.arange(-24.0, 60.0 + 0.5, 2.0)

def material() -> PronySeries:
    return PronySeries.from_table18(COMPOUND)


def moduli(T_C, f_Hz, prony: PronySeries | None = None):
    """Noise-free G'(T, f), G''(T, f) in Pa of the truth above."""
    prony = prony or material()
    T_C = np.asarray(T_C, dtype=float)
    f_Hz = np.asarray(f_Hz, dtype=float)
    aT = 10.0 ** wlf_log10_aT(T_C, WLF["C1"], WLF["C2"], WLF["Tref_C"])
    omega = 2.0 * np.pi * f_Hz * aT
    b1 = 10.0 ** arrhenius_log10_bT(T_C, EA_J_MOL["storage"], WLF["Tref_C"])
    b2 = 10.0 ** arrhenius_log10_bT(T_C, EA_J_MOL["loss"], WLF["Tref_C"])
    return prony.storage(omega) / b1, prony.loss(omega) / b2


def kraus(gamma, Gp_lin, Gpp_lin):
    """Payne-effect moduli at strain amplitude ``gamma`` whose small-strain limit is the linear one."""
    r, gc, m = KRAUS["ratio"], KRAUS["gamma_c"], KRAUS["m"]
    x = (np.asarray(gamma) / gc) ** m
    Gp0 = Gp_lin
    Gp_inf = Gp0 / r
    Gp = Gp_inf + (Gp0 - Gp_inf) / (1.0 + x * x)
    Gpp = Gpp_lin * (1.0 + 1.5 * x / (1.0 + x * x)) * (0.6 + 0.4 / (1.0 + x * x))
    return Gp, Gpp


def _noisy(rng, values):
    return np.asarray(values) * (1.0 + NOISE * rng.standard_normal(np.shape(values)))


def _g(v: float) -> str:
    return f"{v:.6g}"


def write(out: Path, rng) -> list[Path]:
    prony = material()
    written = [_write_lims(out / "ares_lims_frequency_sweeps.txt", rng, prony),
               _write_trios_text(out / "ares_trios_text_sweeps.txt", rng, prony),
               _write_trios_csv(out / "ares_trios_csv_strain_sweeps.csv", rng, prony),
               _write_short_names(out / "ares_orchestrator_frequency_sweeps.txt", rng, prony)]
    return written


def _write_lims(path: Path, rng, prony: PronySeries) -> Path:
    """TRIOS LIMS export: sections, then one [Step] per isotherm (moduli in Pa, strain in %)."""
    lines = [
        "[Version]", "TA Instruments LIMS export format version\t0",
        "[Header]", "Instrument name\t4010-0001", "Run date\t12/01/2026", "Logged-in user at run start\tlab",
        "[Sample]", f"Name\t{COMPOUND}", "Operator\tlabfric sample generator",
        "Notes\tsynthetic: Table 18 Prony series, Table 8 WLF, Table 9 activation energies, 0.5 % noise",
        "[Geometry]", "[Geometry: Standard]", "Name\tRectangular torsion", "Width\t10.0 mm", "Thickness\t2.0 mm",
        "[Procedure]", "Procedure name\tTTS frequency sweeps",
    ]
    names = ["Run time", "Temperature", "Angular frequency", "Frequency", "Oscillation strain",
             "Storage modulus", "Loss modulus", "Tan(delta)", "Complex modulus", "Status bits", "Step time"]
    units = ["s", "°C", "rad/s", "Hz", "%", "Pa", "Pa", "", "Pa", "", "s"]
    t_run = 0.0
    for T in LIMS_TEMPERATURES_C:
        lines += ["[Step]", f"Step name\tFrequency sweep ({T:.1f} °C)",
                  f"Number of points\t{len(LIMS_FREQUENCIES_HZ)}",
                  "Variables\t" + "\t".join(names), "Units\t" + "\t".join(units)]
        Gp, Gpp = moduli(T, LIMS_FREQUENCIES_HZ, prony)
        Gp, Gpp = _noisy(rng, Gp), _noisy(rng, Gpp)
        temps = T + 0.05 * rng.standard_normal(len(Gp))
        step_t = 0.0
        for f, gp, gpp, tc in zip(LIMS_FREQUENCIES_HZ, Gp, Gpp, temps):
            step_t += 5.0 + 2.0 / f
            t_run += 5.0 + 2.0 / f
            row = [_g(t_run), _g(tc), _g(2 * np.pi * f), _g(f), _g(100 * LIMS_STRAIN), _g(gp), _g(gpp),
                   _g(gpp / gp), _g(np.hypot(gp, gpp)), "0x0000", _g(step_t)]
            lines.append("Data point\t" + "\t".join(row))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _comma(v: float) -> str:
    return _g(v).replace(".", ",")


def _write_trios_text(path: Path, rng, prony: PronySeries) -> Path:
    """Older TRIOS text (German locale): BOM, tab separated, decimal comma, moduli in kPa;
    a temperature sweep at 1 Hz and a strain sweep at 20 degC."""
    lines = ["Filename\tH-CB40_sweeps.tri", "Instrument name\tARES-G2 4010-0001", "rundate\t01.12.2026",
             "Operator\tlab", "Geometry\tTorsion rectangular 10 x 2 mm"]
    lines += ["", "[step]", "Temperature ramp 1 Hz (2.5 %)",
              "Temperature\tAngular frequency\tOsc. strain\tStorage modulus\tLoss modulus\tTan(delta)",
              "°C\trad/s\t%\tkPa\tkPa\t"]
    T = TEMPERATURE_SWEEP_C + 0.05 * rng.standard_normal(len(TEMPERATURE_SWEEP_C))
    Gp, Gpp = moduli(TEMPERATURE_SWEEP_C, 1.0, prony)
    Gp, Gpp = _noisy(rng, Gp), _noisy(rng, Gpp)
    for tc, gp, gpp in zip(T, Gp, Gpp):
        lines.append("\t".join([_comma(tc), _comma(2 * np.pi), _comma(2.5), _comma(gp / 1e3),
                                _comma(gpp / 1e3), _comma(gpp / gp)]))
    lines += ["", "[step]", "Strain sweep (20,0 °C)",
              "Temperature\tAngular frequency\tOsc. strain\tStorage modulus\tLoss modulus\tTan(delta)",
              "°C\trad/s\t%\tkPa\tkPa\t"]
    Gp_lin, Gpp_lin = moduli(20.0, 1.0, prony)
    Gp, Gpp = kraus(STRAIN_AMPLITUDES, Gp_lin, Gpp_lin)
    Gp, Gpp = _noisy(rng, Gp), _noisy(rng, Gpp)
    for g, gp, gpp in zip(STRAIN_AMPLITUDES, Gp, Gpp):
        tc = 20.0 + 0.05 * rng.standard_normal()
        lines.append("\t".join([_comma(tc), _comma(2 * np.pi), _comma(100 * g), _comma(gp / 1e3),
                                _comma(gpp / 1e3), _comma(gpp / gp)]))
    path.write_bytes(b"\xef\xbb\xbf" + ("\r\n".join(lines) + "\r\n").encode("utf-8"))
    return path


def _write_trios_csv(path: Path, rng, prony: PronySeries) -> Path:
    """The CSV variant: commas, a blank line between steps, moduli in MPa; strain sweeps."""
    lines = ["Filename,H-CB40_payne.tri", "Instrument name,ARES-G2 4010-0001", "rundate,12/01/2026"]
    for T in STRAIN_SWEEP_TEMPERATURES_C:
        Gp_lin, Gpp_lin = moduli(T, 1.0, prony)
        Gp, Gpp = kraus(STRAIN_AMPLITUDES, Gp_lin, Gpp_lin)
        Gp, Gpp = _noisy(rng, Gp), _noisy(rng, Gpp)
        lines += ["", "[step]", f"Strain sweep ({T:.1f} °C)",
                  "Oscillation strain,Frequency,Temperature,Storage modulus,Loss modulus,Tan(delta)",
                  "%,Hz,°C,MPa,MPa,"]
        for g, gp, gpp in zip(STRAIN_AMPLITUDES, Gp, Gpp):
            tc = T + 0.05 * rng.standard_normal()
            lines.append(",".join([_g(100 * g), "1", _g(tc), _g(gp / 1e6), _g(gpp / 1e6), _g(gpp / gp)]))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _write_short_names(path: Path, rng, prony: PronySeries) -> Path:
    """Orchestrator-style short names, space separated, several temperatures one after another."""
    lines = ["Orchestrator export H-CB40", "Freq G' G\" Temp Strain", "rad/s Pa Pa °C %"]
    freqs = np.logspace(-1, 2, 10)
    for T in SHORT_TEMPERATURES_C:
        Gp, Gpp = moduli(T, freqs, prony)
        Gp, Gpp = _noisy(rng, Gp), _noisy(rng, Gpp)
        for f, gp, gpp in zip(freqs, Gp, Gpp):
            lines.append(" ".join([_g(2 * np.pi * f), _g(gp), _g(gpp), _g(T + 0.05 * rng.standard_normal()), "2.5"]))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
