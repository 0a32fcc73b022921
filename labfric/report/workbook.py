"""results.xlsx: every number of a run, nothing dropped, readable by a person.

Sheets, in order: ``index`` (which sheet holds what, and from which row each table), ``summary``
(the key results, as the report's summary), ``run`` (every step and its status), one ``<n> <step>``
sheet per result with every scalar of its JSON flattened under a readable key (``wlf.C1``,
``drucker.modes.uniaxial.stable_strain_max``, ``mu_hys[2]``) and below them, stacked, each list of
records and each table under its title (a sheet per table made 170 sheets of the demo), then
``parameters`` and ``provenance``. Sheet names are numbered, so they are unique
without truncation marks; the index gives each sheet's full name. Header rows are frozen,
columns sized, numbers formatted.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from labfric import __version__
from labfric.report.headline import format_at
from labfric.measurement import jsonable

_BAD_SHEET_CHARS = re.compile(r"[\[\]:*?/\\]")


def _cell(v: Any) -> Any:
    """A plain Python value for a cell (numpy scalars too); lists and objects as JSON text."""
    if v is None:
        return None
    if hasattr(v, "item") and type(v).__module__ == "numpy":
        v = v.item()
    if isinstance(v, float) and v != v:
        return None
    if isinstance(v, str):
        return v[:32000]
    if isinstance(v, (bool, int, float)):
        return v
    return json.dumps(jsonable(v))[:32000]


def _is_records(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def flatten(obj: Any, prefix: str = "") -> tuple[list[tuple[str, Any]], list[tuple[str, list[dict]]]]:
    """(scalars, record lists) of a JSON value: ``[(dotted key, value)]`` and ``[(dotted key,
    [flat record])]`` where every list of objects becomes a table of its own."""
    scalars: list[tuple[str, Any]] = []
    tables: list[tuple[str, list[dict]]] = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            s, t = flatten(v, key)
            scalars += s
            tables += t
    elif _is_records(obj):
        tables.append((prefix, [dict(flatten_record(r)) for r in obj]))
    elif isinstance(obj, list):
        if not obj:
            scalars.append((prefix, "(empty)"))
        for i, v in enumerate(obj):
            s, t = flatten(v, f"{prefix}[{i}]")
            scalars += s
            tables += t
    else:
        scalars.append((prefix, obj))
    return scalars, tables


def flatten_record(record: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """One row: nested objects and lists inside a record become columns ``a.b``, ``c[0]``."""
    out: list[tuple[str, Any]] = []
    if isinstance(record, dict):
        for k, v in record.items():
            out += flatten_record(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(record, list):
        for i, v in enumerate(record):
            out += flatten_record(v, f"{prefix}[{i}]")
    else:
        out.append((prefix, record))
    return out


class Book:
    """Sheets (name, XML) in order, with numbered readable names and a proper header."""

    def __init__(self):
        self.sheets: list[tuple[str, str]] = []

    def sheet(self, name: str, header: list[str], rows: list[list[Any]], widths: list[float] | None = None,
              bold_rows: frozenset[int] = frozenset()) -> str:
        from labfric.report.xlsx import sheet_xml

        title = sheet_title(name)
        self.sheets.append((title, sheet_xml(header, [[_cell(v) for v in r] for r in rows],
                                             widths or _widths(header, rows), bold_rows=bold_rows)))
        return title


def stacked(parts: list[tuple[str, list[str], list[list[Any]]]]) -> tuple[list[list[Any]], frozenset[int], list[int]]:
    """Tables one below the other in one sheet: an empty row, the table's title, its header, its
    rows. Returns the rows, which of them are bold (titles, headers) and the sheet row (1-based,
    as a spreadsheet counts) where each table's title is."""
    rows: list[list[Any]] = []
    bold: set[int] = set()
    starts = []
    for title, header, body in parts:
        rows.append([])
        starts.append(len(rows) + 2)  # row 1 is the sheet's header
        bold.update((len(rows), len(rows) + 1))
        rows.append([title])
        rows.append(list(header))
        rows += body
    return rows, frozenset(bold), starts


def sheet_title(name: str) -> str:
    return _BAD_SHEET_CHARS.sub("_", name)[:31]


def _widths(header: list[str], rows: list[list[Any]]) -> list[float]:
    widths = []
    for i, h in enumerate(header):
        sample = [len(str(r[i])) for r in rows[:200] if i < len(r) and isinstance(r[i], str)]
        numeric = any(i < len(r) and isinstance(r[i], float) for r in rows[:50])
        widths.append(min(60, max([len(str(h)) + 2, 14 if numeric else 10] + [n + 2 for n in sample])))
    return widths


def _table_rows(records: list[dict]) -> tuple[list[str], list[list[Any]]]:
    columns: dict[str, None] = {}
    for r in records:
        for k in r:
            columns.setdefault(k, None)
    header = list(columns)
    return header, [[r.get(c) for c in header] for r in records]


def _same_as_a_table(records: list[dict], tables: dict[str, Any]) -> str | None:
    """The name of a result table that already holds these records (their columns and values)."""
    for name, frame in tables.items():
        if len(frame) != len(records) or not records:
            continue
        cols = set(records[0])
        if not cols <= set(map(str, frame.columns)):
            continue
        first, last = frame.iloc[0], frame.iloc[-1]
        if all(_equal(records[0][c], first[c]) and _equal(records[-1][c], last[c]) for c in cols):
            return name
    return None


def _equal(a: Any, b: Any) -> bool:
    try:
        if a is None or (isinstance(a, float) and a != a):
            return b is None or (isinstance(b, float) and b != b) or str(b) in ("", "nan", "None")
        if isinstance(a, (int, float)) and not isinstance(a, bool):
            return float(a) == float(b)
        return str(a) == str(b)
    except (TypeError, ValueError):
        return False


def sheets_of_result(n: int, name: str, result) -> list[tuple[str, str, str]]:
    """The sheet of the ``n``-th result (step ``name``): (title, sheet XML, what it holds). It
    depends on the result alone (and its place ``n``), so a run may make it as soon as the step
    has ended (``labfric.report.early``)."""
    data = dict(result.data)
    if result.warnings:
        data["warnings"] = list(result.warnings)
    scalars, record_lists = flatten(data)
    # one sheet per step: every scalar, then its tables and lists of records stacked below
    parts = []
    for field_key, records in record_lists:
        if _same_as_a_table(records, result.tables) is not None:
            continue  # the table below holds these very rows
        header, rows = _table_rows(records)
        parts.append((f"result field {field_key}", header, rows))
    for tname, frame in result.tables.items():
        parts.append((f"table {tname}", [str(c) for c in frame.columns],
                      [list(r) for r in frame.itertuples(index=False)]))
    rows, bold, starts = stacked(parts)
    first = [[k, v] for k, v in scalars]
    shift = len(first)
    step_book = Book()
    step_book.sheet(f"{n} {name}", ["key", "value"], first + rows, widths=[48, 24] + [16] * 30,
                    bold_rows=frozenset(b + shift for b in bold))
    what = "every scalar of the result, flattened" + "".join(
        f"; {title} from row {start + shift}" for (title, _, _), start in zip(parts, starts))
    return [(title, xml, what) for title, xml in step_book.sheets]


def write_workbook(path: Path, view, summaries: dict[str, list], cache_dir: Path | None = None,
                   prepared: dict | None = None) -> None:
    """``view``: a ``labfric.report.RunView``; ``summaries``: step -> its headline rows. With
    ``cache_dir``, each result's sheets are kept there by the step's key and reused; ``prepared``:
    sheets made already, by (step key, n, step name) (a run's, while its steps computed)."""
    book = Book()
    # summary: the same key results as the report's summary, one row per value
    rows = []
    for step, lines in summaries.items():
        for line in lines:
            for p in line.points:
                err = p.error
                plus = err if isinstance(err, (int, float)) and not isinstance(err, bool) else None
                lo, hi = (err if isinstance(err, (list, tuple)) and len(err) == 2 else (None, None))
                rows.append([step, line.label, format_at(p.at, line.over_unit) if p.at is not None else "",
                             p.value, plus, lo, hi, line.unit])
    book.sheet("summary", ["step", "quantity", "at", "value", "±", "low", "high", "unit"], rows,
               widths=[22, 34, 18, 14, 12, 12, 12, 10])
    run_rows = [[s.name, s.outcome, s.analysis_name, s.version,
                 s.seconds, s.error] for s in view.steps]
    run_sheet = ("run", ["step", "status", "analysis", "version", "compute_time_s", "message"], run_rows)

    planned: list[tuple[str, str, str]] = []  # (sheet name, step, what)
    result_sheets: list[tuple[str, str]] = []
    steps_by_name = {st.name: st for st in view.steps}
    prepared = prepared or {}
    for n, (name, result) in enumerate(view.results.items(), start=1):
        key = steps_by_name[name].key if name in steps_by_name else ""
        sheets = prepared.get((key, n, name)) if key else None
        if sheets is not None:
            _store_sheets(cache_dir, key, n, name, sheets)
        else:
            sheets = _cached_sheets(cache_dir, key, n, name)
        if sheets is None:
            sheets = sheets_of_result(n, name, result)
            _store_sheets(cache_dir, key, n, name, sheets)
        for title, xml, what in sheets:
            planned.append((title, name, what))
            result_sheets.append((title, xml))

    index_rows = [["index", "", "this list"], ["summary", "", "key results (as the report's summary)"],
                  ["run", "", "every step, its status and time"]]
    index_rows += [[title, step, what] for title, step, what in planned]
    index_rows += [["parameters", "", "every step's parameters"], ["provenance", "", "input files, readers, sha256"]]
    book.sheet("index", ["sheet", "step", "holds"], index_rows, widths=[34, 24, 90])
    book.sheets.insert(0, book.sheets.pop())  # the index first: a person opens the workbook on it
    book.sheet(*run_sheet, widths=[26, 10, 22, 9, 14, 80])
    head = book.sheets
    book = Book()
    prow = []
    for s in view.steps:
        if s.is_read:
            continue
        units = {p.name: p.unit for p in s.analysis.parameters} if s.analysis is not None else {}
        for k, v in s.params.items():
            prow.append([s.name, s.analysis_name, k, v if not isinstance(v, (list, dict)) else json.dumps(jsonable(v)),
                         units.get(k, "")])
    book.sheet("parameters", ["step", "analysis", "parameter", "value", "unit"], prow, widths=[24, 22, 24, 30, 10])
    prov = []
    for inp in view.inputs:
        for i, m in enumerate(inp.measurements):
            p = m.provenance
            prov.append([inp.id, p.path if p else inp.file, p.sha256 if p else "", p.reader if p else inp.reader,
                         p.reader_version if p else inp.reader_version, json.dumps(p.options if p else inp.options),
                         i, m.kind, m.n_rows])
    prov.append([])
    prov.append(["labfric", __version__, "scene", view.scene_path])
    book.sheet("provenance", ["input", "file", "sha256", "reader", "reader_version", "options", "measurement",
                              "kind", "rows"], prov, widths=[18, 50, 66, 16, 14, 30, 12, 26, 8])
    from labfric.report.xlsx import write_workbook_file

    write_workbook_file(path, head + result_sheets + book.sheets)


#: change when the sheets of a result change, so cached sheets of older labfric are not reused
SHEETS_FORMAT = "2"


def _sheets_path(cache_dir: Path | None, key: str, n: int, name: str) -> Path | None:
    if cache_dir is None or not key:
        return None
    from labfric.run.keys import make_key

    return cache_dir / "sheets" / f"{make_key('sheets', SHEETS_FORMAT, __version__, key, n, name)}.json"


def _cached_sheets(cache_dir, key, n, name) -> list | None:
    path = _sheets_path(cache_dir, key, n, name)
    if path is None:
        return None
    try:
        return [tuple(x) for x in json.loads(path.read_text(encoding="utf-8"))]
    except (OSError, ValueError):
        return None


def _store_sheets(cache_dir, key, n, name, sheets) -> None:
    path = _sheets_path(cache_dir, key, n, name)
    if path is None:
        return
    from labfric.fsutil import write_text

    try:
        write_text(path, json.dumps(sheets, ensure_ascii=False))
    except OSError:
        pass
