"""The measured friction curve and the lubricant's conditions as the prediction analyses read them
(``adhesion``, ``wet_adhesion``): the friction_curve result (or a plain table with speed_m_s, mu)
as arrays, and a condition's ``[conditions.<name>]`` table of the scene.
"""

from __future__ import annotations

import numpy as np

from labfric.errors import InputError

__all__ = ["measured_friction", "condition_table"]


def measured_friction(inputs, exclude_columns=("mu_hys",)) -> dict:
    """{speeds, mu, mu_std, temperature_C, normal_force_N, condition, source} of the friction_curve
    result or a CSV table with speed_m_s, mu [, mu_std]."""
    r = inputs.results.get("friction_curve")
    if r is not None:
        rows = r.data.get("summary") or []
        if not rows:
            raise InputError("friction_curve result has no summary (no set speeds)")
        return {"speeds": np.array([p["speed_m_s"] for p in rows], float),
                "mu": np.array([p["mu"] for p in rows], float),
                "mu_std": np.array([p.get("mu_std") or 0.0 for p in rows], float),
                "temperature_C": r.data.get("temperature_C"), "normal_force_N": r.data.get("normal_force_N"),
                "condition": r.info.get("condition"), "step": r.info.get("step"),
                "source": f"friction_curve step {r.info.get('step') or ''}".strip()}
    for name, t in inputs.tables.items():
        if {"speed_m_s", "mu"} <= set(t.columns) and not any(c in t.columns for c in exclude_columns):
            return {"speeds": t["speed_m_s"].to_numpy(float), "mu": t["mu"].to_numpy(float),
                    "mu_std": (t["mu_std"].to_numpy(float) if "mu_std" in t else np.zeros(len(t))),
                    "temperature_C": None, "normal_force_N": None, "condition": None, "step": None,
                    "source": f"table {name}"}
    return {}


def condition_table(scene: dict, condition: str | None) -> dict:
    """The scene's ``[conditions.<name>]`` table of a condition ({} if none)."""
    if not condition:
        return {}
    found = ((scene or {}).get("conditions") or {}).get(condition)
    return found if isinstance(found, dict) else {}
