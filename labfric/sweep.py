"""Sweeps: one scene, many variants. A ``[sweep]`` table lists settings of the scene with the values
to try; every combination (``mode = "product"``, the default) or the n-th value of every list
together (``mode = "zip"``) is a named variant, a complete scene of its own.

```toml
[sweep]
mode = "product"                                   # or "zip" (all lists of one length)
"material.name" = ["H-CB40", "H-CB80"]             # any key of [material], [substrate], [conditions]
"conditions.pressure_Pa" = [0.1e6, 0.26e6, 0.5e6]
"steps.hysteresis.params.tolerance" = [0.01]       # a step parameter
"inputs.dma.file" = ["a.txt", "b.txt"]             # an input's file (or "inputs.ID.options.KEY")
```

Dotted keys may also be written as TOML tables (``[sweep.conditions] pressure_Pa = [...]``). A
variant's name lists its values (``name=H-CB40, pressure_Pa=260000``); variants share one
results store, so a step whose inputs and parameters do not change across
variants (a DMA master curve when only the pressure is swept) is computed once for all of them.
"""

from __future__ import annotations

import copy
import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from labfric.errors import InputError

__all__ = ["Variant", "expand_sweep", "sweep_settings"]

_SETTABLE = ("material", "substrate", "conditions", "steps", "inputs", "scene")
MAX_VARIANTS = 10_000


@dataclass
class Variant:
    name: str                      # unique, filesystem-safe-ish label
    settings: dict[str, Any]       # dotted setting -> value of this variant
    scene: Any = None              # labfric.scene.Scene


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, dotted + "."))
        else:
            out[dotted] = value
    return out


def sweep_settings(raw: dict[str, Any], path: Path) -> tuple[str, dict[str, list]]:
    """(mode, {dotted setting: values}) of a scene's [sweep] table, checked."""
    table = raw.get("sweep") or {}
    if not isinstance(table, dict):
        raise InputError("[sweep] must be a table of setting = [values]", path)
    table = dict(table)
    mode = str(table.pop("mode", "product"))
    if mode not in ("product", "zip"):
        raise InputError(f"[sweep] mode = {mode!r}: expected 'product' or 'zip'", path)
    settings = _flatten(table)
    if not settings:
        raise InputError("[sweep] lists no settings", path)
    for key, values in settings.items():
        if key.split(".", 1)[0] not in _SETTABLE or "." not in key:
            raise InputError(f"[sweep] {key!r}: a setting is 'material.KEY', 'substrate.KEY', 'conditions.KEY', "
                             "'steps.STEP.params.KEY' or 'inputs.ID.file' / 'inputs.ID.options.KEY'", path)
        if not isinstance(values, list) or not values:
            raise InputError(f"[sweep] {key!r}: expected a non-empty list of values", path)
    if mode == "zip":
        lengths = {len(v) for v in settings.values()}
        if len(lengths) > 1:
            raise InputError("[sweep] mode = 'zip' needs lists of one length, got "
                             + ", ".join(f"{k}: {len(v)}" for k, v in settings.items()), path)
    return mode, settings


def _set(raw: dict[str, Any], key: str, value: Any, path: Path) -> None:
    parts = key.split(".")
    if parts[0] == "inputs":
        if len(parts) < 3:
            raise InputError(f"[sweep] {key!r}: expected inputs.ID.file or inputs.ID.options.KEY", path)
        items = raw.get("inputs") or []
        match = [i for i in items if isinstance(i, dict)
                 and str(i.get("id") or Path(str(i.get("file", ""))).stem) == parts[1]]
        if not match:
            ids = [str(i.get("id") or Path(str(i.get("file", ""))).stem) for i in items if isinstance(i, dict)]
            raise InputError(f"[sweep] {key!r}: no input with id {parts[1]!r} (inputs: {', '.join(ids) or 'none'})",
                             path)
        node = match[0]
        node.setdefault("id", parts[1])
        parts = parts[2:]
    else:
        node = raw
        if parts[0] == "steps" and parts[1] not in (raw.get("steps") or {}):
            raise InputError(f"[sweep] {key!r}: no step named {parts[1]!r}", path)
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise InputError(f"[sweep] {key!r}: {part!r} is not a table", path)
        node = child
    node[parts[-1]] = value


def _label(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    text = str(value)
    return text if len(text) <= 40 else text[:37] + "..."


def expand_sweep(raw: dict[str, Any], path: str | Path) -> list[Variant]:
    """Every variant of the scene ``raw`` (read from ``path``), each with its complete scene."""
    from labfric.scene import scene_from_toml

    path = Path(path)
    mode, settings = sweep_settings(raw, path)
    keys = list(settings)
    combos = (list(zip(*settings.values())) if mode == "zip"
              else list(itertools.product(*settings.values())))
    if len(combos) > MAX_VARIANTS:
        raise InputError(f"[sweep] makes {len(combos)} variants (at most {MAX_VARIANTS})", path)
    base = {k: v for k, v in raw.items() if k != "sweep"}
    # a variant is named by its values under the settings' last names ("pressure_Pa=260000");
    # an input's file by the input's id
    short = {k: k.split(".")[1] if k.startswith("inputs.") and k.endswith(".file") else k.rsplit(".", 1)[-1]
             for k in keys}
    variants, names = [], set()
    for index, combo in enumerate(combos):
        variant_raw = copy.deepcopy(base)
        for key, value in zip(keys, combo):
            _set(variant_raw, key, value, path)
        name = ", ".join(f"{short[k]}={_label(v)}" for k, v in zip(keys, combo))
        if name in names:
            name = f"{name} #{index + 1}"
        names.add(name)
        scene = scene_from_toml(variant_raw, path)
        scene.name = f"{scene.name} [{name}]"
        variants.append(Variant(name=name, settings=dict(zip(keys, combo)), scene=scene))
    return variants
