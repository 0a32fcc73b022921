"""Sample InfraTec IRBIS 3 ASCII exports: heat build-up at the trailing edge of a sliding block.

The truth (thesis section 4.6.1, physics.md section 8): the camera looks at the side of a rubber
block sliding dry on granite at 100 mm/s. The sliding interface is the bottom row of the image
(y index ``HEIGHT - 1``), the trailing edge the left column (x index 0). The temperature is

    T(x, y, t) = T_AIR_C + dT_max(t) * exp(-y_dist / DEPTH_DECAY_M)
                 * (MIDDLE_FRACTION + (1 - MIDDLE_FRACTION) * exp(-x_dist / EDGE_DECAY_M)),
    dT_max(t) = LOG_AMPLITUDE_K * ln(1 + t / LOG_TIME_S),

with x_dist, y_dist the distances of a pixel centre from the trailing edge column and the interface
row (pixel pitch ``PIXEL_PITCH_M``): the hottest pixel is the bottom-left one, at T_AIR_C +
dT_max(t), growing logarithmically with sliding time. Sensor noise: normal, ``NETD_K`` standard
deviation (seeded generator); values written to 0.01 K. ``true_field(t)`` gives the noise-free frame.

Files:

* ``ir_camera_sequence/hbu_0001.asc`` .. ``hbu_0008.asc``: one frame per file, frames at
  ``FRAME_TIMES_S`` (every 5 s from 14:05:31.250, RecTime with milliseconds), ``TempUnit=°C``, tab
  separated, decimal comma, latin-1 header (the degree sign is not UTF-8), ``PixelPitch`` in the
  ``[Parameter]`` block (an assumed key: real exports may not have it, then the reader takes
  ``--option pixel_pitch_m``).
* ``ir_camera_single_frame.csv``: one frame at ``SINGLE_FRAME_TIME_S``, ``TempUnit=K``, semicolon
  separated with a trailing semicolon, decimal comma, RecTime without milliseconds.
* ``ir_camera_lubricated/wet_0001.asc`` .. ``wet_0008.asc``: the lubricated multi-indenter at
  100 mm/s, whose truth is the thesis' reported heat build-up (section 4.6.2: about 7 K steady, with
  the power of its FE friction, Eq. 107, and its thermal data), written from Eq. 117; see the block
  above ``lubricated_field``.
"""

from __future__ import annotations

from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 32, 24
PIXEL_PITCH_M = 0.2e-3
T_AIR_C = 20.0
LOG_AMPLITUDE_K = 3.0
LOG_TIME_S = 1.0
DEPTH_DECAY_M = 1.0e-3
EDGE_DECAY_M = 1.5e-3
MIDDLE_FRACTION = 0.35
NETD_K = 0.05
FRAME_TIMES_S = tuple(5.0 * k for k in range(8))
START = datetime(2018, 3, 22, 14, 5, 31, 250000)
SINGLE_FRAME_TIME_S = 20.0
SINGLE_FRAME_START = datetime(2018, 3, 22, 14, 12, 3)


def max_temperature_rise_K(t_s: float) -> float:
    return LOG_AMPLITUDE_K * float(np.log1p(t_s / LOG_TIME_S))


def true_field(t_s: float) -> np.ndarray:
    """Noise-free frame at sliding time ``t_s``: (HEIGHT, WIDTH) in degC, row 0 at the top."""
    y_dist = (HEIGHT - 1 - np.arange(HEIGHT))[:, None] * PIXEL_PITCH_M
    x_dist = np.arange(WIDTH)[None, :] * PIXEL_PITCH_M
    shape = np.exp(-y_dist / DEPTH_DECAY_M) * (MIDDLE_FRACTION + (1 - MIDDLE_FRACTION) * np.exp(-x_dist / EDGE_DECAY_M))
    return T_AIR_C + max_temperature_rise_K(t_s) * shape


def _header(when: datetime, unit: str, with_ms: bool, pitch: bool) -> list[str]:
    rec_time = when.strftime("%H:%M:%S") + (f".{when.microsecond // 1000:03d}" if with_ms else "")
    lines = ["[Settings]", "Version=3", f"ImageWidth={WIDTH}", f"ImageHeight={HEIGHT}",
             "ShotRange=-40,00;120,00", "CalibRange=-40,00;120,00", f"TempUnit={unit}",
             "[FileInfo]", "Camera=VarioTHERM head II", "Objective=Close-up 0,2 mm",
             "[Parameter]", "Emissivity=0,950", "BKGTemp=20,00", "Transmission=1,000", "Distance=0,30",
             f"RecDate={when.strftime('%d.%m.%Y')}", f"RecTime={rec_time}"]
    if pitch:
        lines.append(f"PixelPitch={PIXEL_PITCH_M * 1e3:.3f} mm".replace(".", ","))
    lines += ["[MeasDefs]", "Mess1=Rect;0;18;8;6;trailing edge", "[Data]"]
    return lines


def _values(frame: np.ndarray, sep: str, trailing: bool) -> list[str]:
    rows = []
    for row in frame:
        text = sep.join(f"{v:.2f}".replace(".", ",") for v in row)
        rows.append(text + (sep if trailing else ""))
    return rows


def write(out: Path, rng: np.random.Generator) -> list[Path]:
    out = Path(out)
    folder = out / "ir_camera_sequence"
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for k, t in enumerate(FRAME_TIMES_S):
        frame = true_field(t) + rng.normal(0.0, NETD_K, (HEIGHT, WIDTH))
        lines = _header(START + timedelta(seconds=t), "°C", with_ms=True, pitch=True) + _values(frame, "\t", False)
        path = folder / f"hbu_{k + 1:04d}.asc"
        path.write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))
        written.append(path)
    frame_k = true_field(SINGLE_FRAME_TIME_S) + rng.normal(0.0, NETD_K, (HEIGHT, WIDTH)) + 273.15
    lines = _header(SINGLE_FRAME_START, "K", with_ms=False, pitch=False) + _values(frame_k, ";", True)
    path = out / "ir_camera_single_frame.csv"
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))
    written.append(path)
    # drawn after the frames above, so those stayed byte for byte as they were
    return written + write_lubricated(out, rng)


# --- a lubricated sequence: the heat build-up the thesis reports (section 4.6.2, issue 19) --------
#
# Truth: the camera looks at the side of the H-CB40 block sliding in water on the multi-indenter at
# 100 mm/s and 0.26 MPa; the interface is the bottom row, pixel pitch PIXEL_PITCH_M, so row
# HEIGHT - 1 - j shows the depth y = j * PIXEL_PITCH_M. The field is the same along the block (x):
#     T(x, y, t) = T_WATER_C + dT(y, t)
# plus the camera's NETD_K noise, frames at LUBRICATED_TIMES_S in ``ir_camera_lubricated/``.
#
# dT is Eq. 117 of the thesis (Carslaw & Jaeger section 2.14: a semi-infinite solid whose surface
# the water holds at T_WATER_C, Eq. 116, with the source Q(y) = Q0 exp(-a y) constant from t = 0),
# evaluated here on its own (``_eq117``), not by labfric's heat build-up model. Nothing in it comes
# from labfric's computed output; every number is a figure the thesis reports:
# - the power per nominal area, Q0 / a = mu sigma0 v: mu = 0.3717, the thesis' FE hysteresis
#   friction on this multi-indenter (Eq. 107), sigma0 = 0.26 MPa, v = 0.1 m/s;
# - the decay rate a such that the steady rise Q0 / (K a^2) = mu sigma0 v / (K a) is the thesis'
#   THESIS_RISE_K = 7 K (section 4.6.2, Fig. 192: "in the case of the multi-indenter was 7 degC"; the
#   thesis' source is constant in time, so its figure is taken as the steady state): 1/a = 0.167 mm;
# - K = 0.230 W/(m K) and k = 1.16e-7 m^2/s, the values the thesis' text uses for H-CB40.
# What the thesis does not give (Q0 and a separately, the time of its figure) is fixed by those
# assumptions; a camera at 0.2 mm per pixel sees the hottest row a few pixels deep.

THESIS_MU_HYS = 0.3717
THESIS_PRESSURE_PA = 0.26e6
THESIS_SPEED_M_S = 0.1
THESIS_RISE_K = 7.0
RUBBER_CONDUCTIVITY_W_MK = 0.230
RUBBER_DIFFUSIVITY_M2_S = 1.16e-7
LUBRICATED_POWER_W_M2 = THESIS_MU_HYS * THESIS_PRESSURE_PA * THESIS_SPEED_M_S
LUBRICATED_A_1_M = LUBRICATED_POWER_W_M2 / (RUBBER_CONDUCTIVITY_W_MK * THESIS_RISE_K)
LUBRICATED_Q0_W_M3 = LUBRICATED_POWER_W_M2 * LUBRICATED_A_1_M
T_WATER_C = 20.0
LUBRICATED_TIMES_S = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0, 80.0)
LUBRICATED_START = datetime(2018, 3, 23, 9, 41, 12, 500000)


def _eq117(y: np.ndarray, t_s: float) -> np.ndarray:
    """The thesis' Eq. 117 with exp(.) erfc(.) written as erfcx(.) exp(-w^2) (no overflow at
    a sqrt(k t) >> 1); the first product's argument u - w is >= 0 on the camera's rows after 0.1 s."""
    from scipy.special import erf, erfc, erfcx

    if t_s <= 0:
        return np.zeros_like(y)
    a, k = LUBRICATED_A_1_M, RUBBER_DIFFUSIVITY_M2_S
    root = np.sqrt(k * t_s)
    u, w = a * root, y / (2.0 * root)
    # exp(u^2 - a y) erfc(u - w) = exp(-w^2) erfcx(u - w), as u^2 - a y = (u - w)^2 - w^2; where
    # u < w the exponent u^2 - 2 u w is < 0 (the clip only spares the rows the other branch takes)
    first = np.where(u - w >= 0, np.exp(-w * w) * erfcx(np.maximum(u - w, 0.0)),
                     np.exp(np.minimum(u * u - a * y, 0.0)) * erfc(np.minimum(u - w, 0.0)))
    second = np.exp(-w * w) * erfcx(u + w)
    scale = LUBRICATED_Q0_W_M3 / (RUBBER_CONDUCTIVITY_W_MK * a * a)
    return scale * (-erf(w) + 1.0 - np.exp(-a * y) + 0.5 * first - 0.5 * second)


def lubricated_field(t_s: float) -> np.ndarray:
    depth = (HEIGHT - 1 - np.arange(HEIGHT)) * PIXEL_PITCH_M
    return T_WATER_C + np.repeat(_eq117(depth.astype(float), float(t_s))[:, None], WIDTH, axis=1)


def write_lubricated(out: Path, rng: np.random.Generator) -> list[Path]:
    folder = Path(out) / "ir_camera_lubricated"
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for k, t in enumerate(LUBRICATED_TIMES_S):
        frame = lubricated_field(t) + rng.normal(0.0, NETD_K, (HEIGHT, WIDTH))
        lines = _header(LUBRICATED_START + timedelta(seconds=t), "°C", with_ms=True, pitch=True) + _values(frame, "\t", False)
        path = folder / f"wet_{k + 1:04d}.asc"
        path.write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))
        written.append(path)
    return written
