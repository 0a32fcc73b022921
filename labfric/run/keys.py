"""The cache-key rules of a scene run, in one place (``tests/run/test_keys.py`` holds them).

A key is a sha256 over the canonical JSON of what determines a step's output, so an unchanged
scene finds every step in the results store and a changed input changes the keys of exactly the
steps that depend on it:

- a **read step** (``read_key``): the file's content hash, the reader's name and version, its
  options, the content hashes of the files the reader says it also reads (a channel map beside a
  LabVIEW file), and the input's condition label when the scene gives one. A file that cannot be
  read has ``unreadable_key`` (its path): it is never found in the store.
- an **analysis step** has a *base key* (``analysis_base_key``): its name and version, the resolved
  parameters (a file parameter as the scene writes it, so a copied scene folder keeps its keys), the
  content hashes of file parameters, the keys of its read steps, the names of the
  upstream results it is given and the scene tables it reads (``Analysis.scene_keys``). Its key
  (``analysis_key``) is the base plus the keys of the upstream steps it is given.

What an analysis is given is decided by the plan, not guessed while it runs: every result of its
``needs``; of its ``uses`` and ``collects``, those present in the scene, narrowed by the analysis'
own declaration (``Analysis.reads``: the results it reads under its parameters) and, for
``collects``, by ``Analysis.collects_with`` (only the steps built on the same upstream step as its
own). The analysis receives exactly those results in ``Inputs.results``, so it cannot read one its
key does not cover. An analysis that declares nothing is given (and keyed on) everything present.
"""

from __future__ import annotations

import hashlib
from typing import Any

from labfric.analysis import Analysis, canonical_json


def make_key(*parts: Any) -> str:
    """The sha256 of the canonical JSON of ``parts`` (sorted keys, floats exactly)."""
    return hashlib.sha256(canonical_json(list(parts)).encode()).hexdigest()


def read_key(file_sha256: str, reader: str, reader_version: str, options: dict[str, str],
             dependency_hashes: list[str], condition: str | None = None) -> str:
    """The key of reading one input file (see the module docstring)."""
    labels = [{"condition": condition}] if condition else []  # unlabelled keys stay as they were
    return make_key("read", file_sha256, reader, reader_version, options, dependency_hashes, *labels)


def unreadable_key(path: Any) -> str:
    """The key of an input that cannot be read (missing, no reader): never in the store."""
    return make_key("unreadable", str(path))


def analysis_base_key(analysis: Analysis, params: dict[str, Any], file_hashes: dict[str, str],
                      read_keys: list[str], upstream_names: list[str], scene_context: Any) -> str:
    """Everything of an analysis step but the keys of its upstream results."""
    return make_key("analysis", analysis.name, analysis.version, params, file_hashes, sorted(read_keys),
                    sorted(upstream_names), scene_context)


def analysis_key(base_key: str, upstream_keys: dict[str, str]) -> str:
    """A step's key: its base and the keys of the upstream results it is given (result -> key)."""
    return make_key("analysis-exact", base_key, dict(sorted(upstream_keys.items())))


def scene_context_key(analysis: Analysis, context: dict[str, Any]) -> dict[str, Any]:
    """An analysis that reads the scene's tables directly (``scene_keys``) depends on them too."""
    return {k: context.get(k) for k in analysis.scene_keys}
