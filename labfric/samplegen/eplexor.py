"""Eplexor sample file: a synthetic Netzsch GABO Eplexor export (``.xlsx``) of a temperature-frequency
sweep in tension, in the layout of the real exports (sheets ``Exported Data`` with a names row and a
units row, and ``Data header`` with the test settings).

The real Eplexor exports the reader was written against are other people's files: they stay in the
project's shared reference folder (``../shared/reference/real_exports/``) and tests read them from
there; nothing of them is copied here.

Truth (what tests compare with):
* material: the ARES sample's H-CB40 (``labfric.samplegen.ares``: Table 18 Prony series, Table 8
  WLF C1 = 4.87, C2 = 70.25 degC at Tref = 20 degC, Table 9 Arrhenius vertical shifts), in tension:
  E = 3 G (incompressible rubber);
* ``TEMPERATURES_C`` isotherms (-20 .. 60 degC in 10 K steps), ``FREQUENCIES_HZ`` per isotherm
  (0.5 .. 50 Hz, 3 per decade, the Eplexor's range); isotherms follow one another in the sheet;
* E', E'', |E*| in MPa, tan delta, ``Strain dyn`` 0.1 %, ``T`` scattering by 0.05 K around the set
  point; noise 0.5 % multiplicative on E' and E'' (normal); cells hold 6 significant digits;
* ``Data header``: measurement type ``Temp. Freq. Sweep``, cuboid 10 mm x 2 mm, deformation tension.
"""

from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path

import numpy as np

from labfric.samplegen import ares

FILE = "eplexor_synthetic_sweeps.xlsx"
TEMPERATURES_C = np.arange(-20.0, 60.0 + 0.5, 10.0)
FREQUENCIES_HZ = np.round(np.logspace(np.log10(0.5), np.log10(50.0), 7), 6)
STRAIN_PERCENT = 0.1
TENSION_FACTOR = 3.0  # E = 2 (1 + nu) G with nu = 1/2
NOISE = 0.005
SPECIMEN_MM = {"width": 10.0, "thickness": 2.0, "length": 10.0}
#: a fixed time stamp inside the workbook, so the file is the same byte for byte on every run
FIXED_TIME = "2026-01-12T09:30:00Z"


def moduli_MPa(T_C, f_Hz):
    """Noise-free E'(T, f), E''(T, f) in MPa of the truth above."""
    g1, g2 = ares.moduli(T_C, f_Hz)
    return TENSION_FACTOR * g1 / 1e6, TENSION_FACTOR * g2 / 1e6


def _g(v: float) -> float:
    return float(f"{v:.6g}")


def write(out: Path, rng) -> list[Path]:
    from openpyxl import Workbook

    wb = Workbook()
    ws = wb.active
    ws.title = "Exported Data"
    ws.append(["Nr", "F stat.", "Strain stat", "Strain dyn", "Time", "f", "T", "E'", "E''", "|E*|", "tan delta"])
    ws.append(["", "N", "%", "%", "s", "Hz", "°C", "MPa", "MPa", "MPa", ""])
    k, t_run = 0, 0.0
    for T in TEMPERATURES_C:
        for f in FREQUENCIES_HZ:
            k += 1
            t_run += 30.0
            e1, e2 = moduli_MPa(T, f)
            e1 = float(e1) * (1.0 + NOISE * rng.standard_normal())
            e2 = float(e2) * (1.0 + NOISE * rng.standard_normal())
            T_meas = T + 0.05 * rng.standard_normal()
            ws.append([k, _g(2.0 + 0.01 * rng.standard_normal()), 1.0, STRAIN_PERCENT, t_run, _g(f), _g(T_meas),
                       _g(e1), _g(e2), _g(float(np.hypot(e1, e2))), _g(e2 / e1)])
    hdr = wb.create_sheet("Data header")
    hdr.append(["Measurement type:", "Temp. Freq. Sweep"])
    hdr.append(["Date / Time:", "12.01.2026 09:30:00"])
    hdr.append(["Material / Remark:", "H-CB40 (synthetic: labfric.samplegen, Table 18 / Table 8 / Table 9)"])
    hdr.append(["Deformation:", "tension"])
    hdr.append([])
    hdr.append(["Sample shape:", "Width:", "Thickness:", "Length:"])
    hdr.append(["Cuboid", SPECIMEN_MM["width"], SPECIMEN_MM["thickness"], SPECIMEN_MM["length"]])
    buffer = io.BytesIO()
    wb.save(buffer)
    path = Path(out) / FILE
    path.write_bytes(_reproducible(buffer.getvalue()))
    return [path]


def _reproducible(xlsx: bytes) -> bytes:
    """The same workbook with fixed time stamps (openpyxl writes the time of saving into
    docProps/core.xml and into every zip entry)."""
    source = zipfile.ZipFile(io.BytesIO(xlsx))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as target:
        for info in source.infolist():
            data = source.read(info.filename)
            if info.filename == "docProps/core.xml":
                data = re.sub(rb"(<dcterms:(?:created|modified)[^>]*>)[^<]*(<)",
                              rb"\g<1>" + FIXED_TIME.encode() + rb"\g<2>", data)
            fixed = zipfile.ZipInfo(info.filename, date_time=(2026, 1, 12, 9, 30, 0))
            fixed.compress_type = zipfile.ZIP_DEFLATED
            fixed.external_attr = info.external_attr
            target.writestr(fixed, data)
    return out.getvalue()
