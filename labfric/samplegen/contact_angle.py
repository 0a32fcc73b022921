"""Sample sessile-drop contact angle exports (DataPhysics SCA 20 / OCA style and others).

The truth: the angles come from the OWRK forward model (physics.md section 6, thesis Eq. 111),

    (1 + cos theta) gamma_L = 2 (sqrt(gamma_S^d gamma_L^d) + sqrt(gamma_S^p gamma_L^p)),

for the solid ``SOLID`` (a rubber with gamma^d = 28.0, gamma^p = 2.5 mN/m) and the test liquids
``LIQUIDS`` (literature values as commonly tabulated, after Ström, Fredriksson and Stenius,
J. Colloid Interface Sci. 119 (1987) 352: water 72.8 = 21.8 d + 51.0 p, diiodomethane 50.8 =
50.8 d + 0 p, ethylene glycol 47.7 = 26.4 d + 21.3 p (the same values as labfric.models.liquids); the split printed in the thesis' Table 14
differs, see tables/README). ``true_theta_deg(liquid)`` gives the model angle.

Drop-to-drop scatter: drop k of every liquid sits ``DROP_OFFSETS_DEG[k]`` away from the model angle
(the offsets average to zero, so the mean over the five drops is the model angle). Within one drop,
the left angle is ``ASYMMETRY_DEG / 2`` above and the right one below the drop's angle, each frame
with normal noise of ``FRAME_NOISE_DEG`` (seeded generator); angles are written to 0.1 deg.
Volume falls by evaporation (``EVAPORATION_PER_S`` relative per second); the baseline is the
diameter of the spherical cap of that volume and angle.

Files:

* ``contact_angle_sca_water.txt``: SCA per-frame log of drop 1 of water, German locale (decimal
  comma), cp1252, the liquid named in the header; columns ``No.``, ``Time [s]``, ``CA left [°]``,
  ``CA right [°]``, ``CA mean``, ``Volume [µl]``, ``Baseline [mm]``.
* ``contact_angle_sca_diiodomethane.txt``: the same for diiodomethane, decimal point, UTF-8, and
  no liquid line in the header: the liquid comes from the file name.
* ``contact_angle_theta_ethylene_glycol.txt``: another instrument's log (``Time Theta(L) Theta(R)
  Mean Dev. Height Width Area Volume Messages``) of drop 1 of ethylene glycol, with one frame whose
  fit failed (empty angles, a message).
* ``contact_angle_liquids.csv``: one row per liquid and drop (5 drops each), semicolon separated,
  decimal comma, with the liquid's surface tension and its dispersive and polar parts as columns.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

SOLID = {"name": "H-CB40", "gamma_dispersive_mN_m": 28.0, "gamma_polar_mN_m": 2.5}

#: liquid -> (total, dispersive, polar) surface tension in mN/m (Ström et al. 1987 / common tables)
LIQUIDS: dict[str, tuple[float, float, float]] = {
    "water": (72.8, 21.8, 51.0),
    "diiodomethane": (50.8, 50.8, 0.0),
    "ethylene_glycol": (47.7, 26.4, 21.3),
}
LIQUID_LABELS = {"water": "Water", "diiodomethane": "Diiodomethane", "ethylene_glycol": "Ethylene glycol"}

DROP_OFFSETS_DEG = (0.9, -0.6, 0.3, -1.2, 0.6)  # drop-to-drop scatter, mean 0
ASYMMETRY_DEG = 0.8
FRAME_NOISE_DEG = 0.3
EVAPORATION_PER_S = 0.002
FRAMES = 30
FRAME_INTERVAL_S = 0.5
DROP_VOLUME_UL = {"water": 5.0, "diiodomethane": 3.0, "ethylene_glycol": 4.0}


def true_theta_deg(liquid: str, solid: dict = SOLID) -> float:
    """Contact angle of ``liquid`` on ``solid`` from the OWRK forward model, in degrees."""
    total, disp, polar = LIQUIDS[liquid]
    cos_theta = 2.0 * (math.sqrt(solid["gamma_dispersive_mN_m"] * disp)
                       + math.sqrt(solid["gamma_polar_mN_m"] * polar)) / total - 1.0
    return math.degrees(math.acos(cos_theta))


def drop_theta_deg(liquid: str, drop: int) -> float:
    """The angle of drop ``drop`` (1-based) of ``liquid``: model angle plus its offset."""
    return true_theta_deg(liquid) + DROP_OFFSETS_DEG[drop - 1]


def baseline_mm(volume_ul: float, theta_deg: float) -> float:
    """Base diameter of a spherical cap of ``volume_ul`` (mm3) with contact angle ``theta_deg``."""
    th = math.radians(theta_deg)
    shape = 2.0 - 3.0 * math.cos(th) + math.cos(th) ** 3
    radius = (3.0 * volume_ul * math.sin(th) ** 3 / (math.pi * shape)) ** (1.0 / 3.0)
    return 2.0 * radius


def frames(liquid: str, drop: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    theta = drop_theta_deg(liquid, drop)
    time = np.arange(FRAMES) * FRAME_INTERVAL_S
    left = theta + ASYMMETRY_DEG / 2 + rng.normal(0.0, FRAME_NOISE_DEG, FRAMES)
    right = theta - ASYMMETRY_DEG / 2 + rng.normal(0.0, FRAME_NOISE_DEG, FRAMES)
    left, right = np.round(left, 1), np.round(right, 1)
    volume = DROP_VOLUME_UL[liquid] * (1.0 - EVAPORATION_PER_S * time)
    base = np.array([baseline_mm(v, 0.5 * (a + b)) for v, a, b in zip(volume, left, right)])
    return {"time_s": time, "left": left, "right": right, "mean": np.round(0.5 * (left + right), 2),
            "volume_ul": volume, "baseline_mm": base}


def _sca_log(path: Path, liquid: str, rng: np.random.Generator, comma: bool, name_liquid: bool) -> None:
    f = frames(liquid, 1, rng)

    def num(value: float, digits: int) -> str:
        text = f"{value:.{digits}f}"
        return text.replace(".", ",") if comma else text

    total = LIQUIDS[liquid][0]
    lines = ["SCA 20 - Contact Angle System OCA", "Software:\tSCA20 4.5.14", "Date:\t22.03.2018",
             "Time:\t11:02:37", f"Sample:\t{SOLID['name']}"]
    if name_liquid:
        lines += [f"Liquid:\t{LIQUID_LABELS[liquid]}", f"Surface tension [mN/m]:\t{num(total, 2)}"]
    lines += ["Method:\tEllipse fitting", f"Temperature [°C]:\t{num(20.0, 1)}", "",
              "No.\tTime [s]\tCA left [°]\tCA right [°]\tCA mean\tVolume [µl]\tBaseline [mm]"]
    for k in range(FRAMES):
        lines.append("\t".join([str(k + 1), num(f["time_s"][k], 2), num(f["left"][k], 1), num(f["right"][k], 1),
                                num(f["mean"][k], 2), num(f["volume_ul"][k], 3), num(f["baseline_mm"][k], 3)]))
    text = "\r\n".join(lines) + "\r\n"
    path.write_bytes(text.encode("cp1252" if comma else "utf-8"))


def _theta_log(path: Path, liquid: str, rng: np.random.Generator) -> None:
    f = frames(liquid, 1, rng)
    failed_frame = 17  # the fit lost the baseline in this frame: no angles, a message
    lines = ["Optical tensiometer log - Recording: EG on H-CB40", "",
             "Time\tTheta(L)\tTheta(R)\tMean\tDev.\tHeight\tWidth\tArea\tVolume\tMessages",
             "[s]\t[deg]\t[deg]\t[deg]\t[deg]\t[mm]\t[mm]\t[mm2]\t[ul]\t"]
    for k in range(FRAMES):
        width = f["baseline_mm"][k]
        theta = math.radians(f["mean"][k])
        height = 0.5 * width * (1.0 - math.cos(theta)) / math.sin(theta)
        area = math.pi * (0.25 * width ** 2 + height ** 2)
        if k == failed_frame:
            lines.append(f"{f['time_s'][k]:.3f}\t\t\t\t\t\t\t\t\tBaseline not found")
            continue
        dev = abs(f["left"][k] - f["right"][k]) / 2.0
        lines.append(f"{f['time_s'][k]:.3f}\t{f['left'][k]:.2f}\t{f['right'][k]:.2f}\t{f['mean'][k]:.2f}\t"
                     f"{dev:.2f}\t{height:.3f}\t{width:.3f}\t{area:.3f}\t{f['volume_ul'][k]:.3f}\t")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _liquid_table(path: Path) -> None:
    lines = ["Liquid;Drop;Theta [°];Gamma total [mN/m];Gamma d [mN/m];Gamma p [mN/m]"]
    for liquid, (total, disp, polar) in LIQUIDS.items():
        for drop in range(1, len(DROP_OFFSETS_DEG) + 1):
            fields = [LIQUID_LABELS[liquid], str(drop), f"{drop_theta_deg(liquid, drop):.1f}",
                      f"{total:.1f}", f"{disp:.1f}", f"{polar:.1f}"]
            lines.append(";".join(v.replace(".", ",") for v in fields))
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))


def write(out: Path, rng: np.random.Generator) -> list[Path]:
    out = Path(out)
    files = {
        "water": out / "contact_angle_sca_water.txt",
        "diiodomethane": out / "contact_angle_sca_diiodomethane.txt",
        "ethylene_glycol": out / "contact_angle_theta_ethylene_glycol.txt",
        "table": out / "contact_angle_liquids.csv",
    }
    _sca_log(files["water"], "water", rng, comma=True, name_liquid=True)
    _sca_log(files["diiodomethane"], "diiodomethane", rng, comma=False, name_liquid=False)
    _theta_log(files["ethylene_glycol"], "ethylene_glycol", rng)
    _liquid_table(files["table"])
    return list(files.values())
