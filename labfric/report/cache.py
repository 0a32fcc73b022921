"""The fragment cache: rendered report sections by key, as small JSON files in the results store's
folder (``<store>.d/report/``). A key is made of the step's own key and the source of the code that
draws it (``code_hash``), so a rerun renders only the sections of steps whose key or code changed.
"""

from __future__ import annotations

import hashlib
import inspect
import json
from pathlib import Path
from typing import Any

from labfric.fsutil import write_text

_SOURCE_HASHES: dict[str, str] = {}


def code_hash(fn: Any) -> str:
    """The hash of the source file that defines ``fn`` (the code that draws a section)."""
    try:
        path = inspect.getsourcefile(fn) or ""
    except TypeError:
        path = ""
    if path not in _SOURCE_HASHES:
        try:
            _SOURCE_HASHES[path] = hashlib.sha256(Path(path).read_bytes()).hexdigest() if path else ""
        except OSError:
            _SOURCE_HASHES[path] = ""
    return _SOURCE_HASHES[path]


def plugin_code_key(reg, hook_name: str) -> list[str]:
    """Every implementation of a report hook takes part in the key: a new plugin changes it."""
    impls = getattr(reg.pm.hook, hook_name).get_hookimpls()
    return sorted(f"{i.plugin_name}:{code_hash(i.function)}" for i in impls)


class FragmentCache:
    """Rendered sections by key, as small JSON files in the store's folder."""

    def __init__(self, folder: Path | None):
        self.folder = folder
        self.hits = 0
        self.misses = 0

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.json"

    def holds(self, key: str) -> bool:
        """Whether a section of this key is kept (without reading it)."""
        return self.folder is not None and bool(key) and self._path(key).is_file()

    def get(self, key: str) -> list[dict] | None:
        if self.folder is None or not key:
            return None
        try:
            items = json.loads(self._path(key).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        self.hits += 1
        return items

    def put(self, key: str, items: list[dict]) -> None:
        if self.folder is None or not key:
            return
        try:
            write_text(self._path(key), json.dumps(items, ensure_ascii=False))
        except OSError:
            pass  # a read-only store folder: the report is still written, only not cached
