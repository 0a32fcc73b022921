"""Writing what a run produced: report.html (self-contained), results.xlsx, results.json.

The report answers first: a summary (compound, substrate, conditions, the key result of every
step with its uncertainty and a link to its section, failed steps, warnings), then the sections
by their ``order``, then the run table and the provenance, collapsed. It is one HTML file with
every figure inlined as SVG and no external resource, so it opens in any browser with no network.
Sections come from the ``report_section`` hook (each analysis' ``report(result)``), summary lines
from ``report_summary`` (each analysis' ``headline``), input views from ``report_input_section``.

Rendering figures is what costs: each step's rendered sections are cached in the results store's
folder (``<store>.d/report/``) under a key made of the step's own key and the source of the code
that draws it, so a rerun renders only the sections of steps whose key changed.

All files are written atomically; a figure or section that fails is replaced by a note, so one
bad plot never loses the report.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import inspect
import json
import re
import time
from dataclasses import dataclass, field
from html import escape
from pathlib import Path
from typing import Any

from labfric import __version__
from labfric.analysis import ReportSection, Result
from labfric.fsutil import atomic_path, write_text
from labfric.headline import HeadlineRow, format_at, format_number, format_value, one_unit_spelling, words
from labfric.measurement import jsonable

#: change when the HTML of a section changes, so cached fragments of older labfric are not reused
REPORT_FORMAT = "4"

#: analyses whose key results the summary shows first, in this order (the material chain from
#: the DMA to the friction); the others follow in plan order
SUMMARY_FIRST = ("friction_prediction", "glass_transition", "mastering", "hyperelastic", "prony", "hysteresis",
                 "adhesion", "heat_buildup", "surface_energy", "friction_curve")

CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#1d232b;background:#fafbfc}
header{background:#243447;color:#fff;padding:18px 28px}
header h1{margin:0;font-size:22px} header p{margin:4px 0 0;opacity:.8;font-size:13px}
nav{padding:8px 28px;background:#e9eef4;font-size:13px}
nav ul{list-style:none;margin:0;padding:0;columns:3 16em} nav li{margin:2px 0;break-inside:avoid}
nav a{color:#243447}
main{padding:8px 28px 40px;max-width:1200px}
@media screen and (min-width:1100px){
  nav{position:fixed;top:0;left:0;bottom:0;width:230px;overflow-y:auto;padding:12px 14px}
  nav ul{columns:auto} header,main{margin-left:230px}
}
ul.kv{list-style:none;margin:0;padding:0;display:flex;flex-wrap:wrap;gap:2px 18px}
ul.kv li{white-space:normal} ul.kv .q{color:#46505c} .at{color:#666;font-size:12px}
table.keys{width:100%} table.keys td:first-child{white-space:nowrap;width:1%}
section,details.end{background:#fff;border:1px solid #dde3ea;border-radius:6px;margin:18px 0;padding:6px 18px 14px;
  overflow-wrap:anywhere;max-width:100%}
details.end summary{font-size:16px;font-weight:600;padding:8px 0;cursor:pointer}
h2{font-size:18px;border-bottom:1px solid #e3e8ee;padding-bottom:6px} h3{font-size:14px}
.tablewrap{overflow-x:auto;max-width:100%}
.lead{display:flex;flex-wrap:wrap;gap:14px;align-items:flex-start} .lead>.keysbox{flex:1 1 520px}
.leadfigs{flex:1 1 380px;max-width:520px} .leadfigs figure{margin:0 0 8px} .leadfigs svg{width:100%;height:auto}
table{border-collapse:collapse;font-size:12.5px;margin:8px 0}
td,th{border:1px solid #dde3ea;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f2f5f8;font-weight:600} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
table.meta th{width:180px} figure{margin:10px 0;max-width:100%} figcaption{font-size:12.5px;color:#444}
.failed{color:#a11} .cached{color:#2b6} .executed{color:#25a} .warn{color:#a60} .skipped{color:#a11}
.svgwrap{max-width:100%;overflow:hidden} .svgwrap svg{max-width:100%;height:auto;display:block}
#summary .conditions td,#summary .conditions th{font-size:13px}
@media print{
  body{background:#fff;font-size:11pt} header{background:#fff;color:#000;padding:0 0 8px;border-bottom:1px solid #000}
  nav{display:none} main,header{padding:0;max-width:none;margin-left:0}
  section,details.end{border:none;padding:0;margin:0 0 12px}
  section{break-before:auto} figure,table{break-inside:avoid} h2{break-after:avoid}
  .svgwrap svg{max-height:20cm} a{color:#000;text-decoration:none}
}
"""

#: closed <details> would print closed: open them for printing
PRINT_JS = ("window.addEventListener('beforeprint',function(){document.querySelectorAll('details')"
            ".forEach(function(d){d.open=true})});")


# --- what a report shows: a neutral view of a run (from a run, or from its results.json) ---------

@dataclass
class StepView:
    name: str
    status: str
    analysis: Any = None  # the Analysis, None for a read step or an unknown analysis
    analysis_name: str = ""
    version: str = ""
    key: str = ""
    error: str = ""
    result: Result | None = None
    params: dict[str, Any] = field(default_factory=dict)
    seconds: float | None = None
    is_read: bool = False


@dataclass
class InputView:
    id: str
    file: str
    reader: str
    reader_version: str
    options: dict[str, Any]
    key: str = ""
    measurements: list = field(default_factory=list)


@dataclass
class RunView:
    scene_name: str
    scene_path: str
    material: dict[str, Any]
    substrate: dict[str, Any]
    conditions: dict[str, Any]
    steps: list[StepView]
    inputs: list[InputView]
    cache_dir: Path | None = None
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def results(self) -> dict[str, Result]:
        return {s.name: s.result for s in self.steps if s.result is not None and not s.is_read}


def view_of_outcome(scene, outcome) -> RunView:
    steps, inputs = [], []
    for s in outcome.plan.steps:
        if hasattr(s, "input_id"):  # a read step (the runner's ReadStep; no import: the runner imports us)
            steps.append(StepView(name=s.name, status=outcome.status.get(s.name, ""), key=s.key,
                                  error=outcome.failed.get(s.name, ""), analysis_name="read " + s.reader,
                                  version=s.reader_version, is_read=True))
            inputs.append(InputView(id=s.input_id, file=str(s.path), reader=s.reader, reader_version=s.reader_version,
                                    options=dict(s.options), key=s.key,
                                    measurements=outcome.measurements.get(s.input_id, [])))
        else:
            result = outcome.results.get(s.name)
            steps.append(StepView(name=s.name, status=outcome.status.get(s.name, ""), analysis=s.analysis,
                                  analysis_name=s.analysis.name, version=str(s.analysis.version), key=s.key,
                                  error=outcome.failed.get(s.name, ""), result=result, params=dict(s.params),
                                  seconds=(result.info.get("wall_time_s") if result is not None else None)))
    cache = None
    if outcome.store_path is not None:
        cache = Path(outcome.store_path).with_name(Path(outcome.store_path).name + ".d") / "report"
    return RunView(scene_name=scene.name, scene_path=str(scene.path), material=scene.material,
                   substrate=scene.substrate, conditions=scene.conditions, steps=steps, inputs=inputs,
                   cache_dir=cache)


def view_of_results_json(path: Path, reg) -> RunView:
    """A stored run (``results.json``) as a report view: results and input measurements from the
    results store when it is still there (tables, figures), else the JSON data alone."""
    from labfric.errors import InputError
    from labfric.store import ResultStore

    path = Path(path)
    if not path.is_file():
        raise InputError("no such results file (expected the results.json of 'labfric run')", path)
    try:
        obj = json.loads(path.read_text(encoding="utf-8-sig"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"not a labfric results.json ({exc})", path) from None
    if not isinstance(obj, dict) or "results" not in obj or "plan" not in obj:
        raise InputError("not the results.json of a scene run (no 'plan' and 'results')", path)
    keys = obj.get("keys", {})
    store_file = Path(obj["store"]) if obj.get("store") else None
    if store_file is not None and not store_file.is_file() and (path.parent / store_file.name).is_file():
        store_file = path.parent / store_file.name  # a relative store path of a run made elsewhere
    store = None
    if store_file is not None and store_file.is_file():
        try:
            store = ResultStore(store_file)
        except InputError:
            store = None
    failed = {f["step"]: f["error"] for f in obj.get("failed_steps", [])}
    executed = set(obj.get("executed_steps", [])) | set(obj.get("executed_reads", []))
    cached = set(obj.get("cached_steps", [])) | set(obj.get("cached_reads", []))
    inputs_by_id = {i["id"]: i for i in obj.get("inputs", [])}
    steps, inputs = [], []
    try:
        for name in obj["plan"]:
            status = ("failed" if name in failed and not failed[name].startswith("skipped") else
                      "skipped" if name in failed else "executed" if name in executed else
                      "cached" if name in cached else "")
            if name.startswith("read:"):
                info = inputs_by_id.get(name[5:], {})
                ms = (store.get_measurements(keys[name]) if store is not None and name in keys else None) or []
                steps.append(StepView(name=name, status=status, key=keys.get(name, ""), error=failed.get(name, ""),
                                      analysis_name="read " + str(info.get("reader", "?")),
                                      version=str(info.get("reader_version", "")), is_read=True))
                inputs.append(InputView(id=name[5:], file=str(info.get("file", "")), reader=str(info.get("reader", "?")),
                                        reader_version=str(info.get("reader_version", "")),
                                        options=info.get("options", {}), key=keys.get(name, ""), measurements=ms))
                continue
            stored = obj["results"].get(name)
            result = None
            if stored is not None:
                result = Result.from_json(stored)
                full = store.get_result(keys[name]) if store is not None and name in keys else None
                if full is not None:
                    result = full
            info = (result.info if result is not None else {}) or {}
            aname = info.get("analysis", "")
            try:
                analysis = reg.analysis(aname) if aname else None
            except Exception:  # the plugin is gone: the report shows its data without its section
                analysis = None
            steps.append(StepView(name=name, status=status, analysis=analysis, analysis_name=aname,
                                  version=str(info.get("version", "")), key=keys.get(name, ""),
                                  error=failed.get(name, ""), result=result, params=info.get("parameters", {}),
                                  seconds=info.get("wall_time_s")))
    finally:
        if store is not None:
            store.close()
    scene = obj.get("scene", {})
    cache = store_file.with_name(store_file.name + ".d") / "report" if store_file is not None else None
    return RunView(scene_name=str(scene.get("name", "")), scene_path=str(scene.get("file", "")),
                   material=scene.get("material", {}) or {}, substrate=scene.get("substrate", {}) or {},
                   conditions=scene.get("conditions", {}) or {}, steps=steps, inputs=inputs, cache_dir=cache)


# --- HTML pieces -----------------------------------------------------------------------------------

def _fmt(value: Any) -> str:
    return format_number(value)


def _column_formatter(values: list) -> Any:
    """One number format for a whole column: fixed with 4 significant digits when every value is
    between 1e-3 and 1e5, else scientific for all."""
    nums = [v for v in values if isinstance(v, float) and v == v and v not in (float("inf"), float("-inf"))]
    if nums and all(v == 0 or 1e-3 <= abs(v) < 1e5 for v in nums):
        return lambda v: format_number(v) if isinstance(v, float) else _fmt(v)
    return lambda v: (f"{v:.3e}" if isinstance(v, float) and v == v else _fmt(v))


def html_table(frame, max_rows: int = 60) -> str:
    rows = frame.head(max_rows)
    head = "".join(f"<th>{escape(one_unit_spelling(str(c)))}</th>" for c in rows.columns)
    columns = [rows[c].tolist() for c in rows.columns]
    formats = [_column_formatter(col) for col in columns]
    body = []
    for r in range(len(rows)):
        cells = []
        for col, fmt in zip(columns, formats):
            v = col[r]
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            text = escape(fmt(v) if num else ("" if v is None else str(v)))
            cells.append(f"<td class='num'>{text}</td>" if num else f"<td>{text}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = f"<p>({len(frame) - max_rows} more rows in results.xlsx)</p>" if len(frame) > max_rows else ""
    return f"<div class='tablewrap'><table><tr>{head}</tr>{''.join(body)}</table></div>{more}"


def caption_in_words(caption: str, captions: dict[str, str] | None = None) -> str:
    """A figure id ('tan_delta_peak') becomes the analysis' caption for it, else words; a caption
    that is already words is kept."""
    caption = one_unit_spelling(caption)
    if " " not in caption.strip():
        return (captions or {}).get(caption) or words(caption)
    return caption


def _figure_html(caption: str, fig: Any, captions: dict[str, str] | None = None) -> str:
    from labfric.figures import to_svg

    caption = caption_in_words(caption, captions)
    try:
        svg = fig if isinstance(fig, str) else to_svg(fig)
    except Exception as exc:
        return f"<p class='warn'>figure {escape(caption)} could not be drawn: {escape(str(exc))}</p>"
    return (f"<figure><div class='svgwrap' role='img' aria-label='{escape(caption)}'>{svg}</div>"
            f"<figcaption>{escape(caption)}</figcaption></figure>")


def _section_body(section: ReportSection, captions: dict[str, str] | None = None) -> str:
    parts = [section.html]
    for caption, fig in section.figures:
        parts.append(_figure_html(caption, fig, captions))
    for caption, frame in section.tables:
        parts.append(f"<h3>{escape(one_unit_spelling(caption))}</h3>{html_table(frame)}")
    return "\n".join(parts)


def _as_sections(value: Any) -> list[ReportSection]:
    if value is None:
        return []
    if isinstance(value, ReportSection):
        return [value]
    return [v for v in value if isinstance(v, ReportSection)]


def _generic_section(step: str, result: Result) -> ReportSection:
    """For a result whose analysis has no report: its scalar values as a table."""
    rows = [(k, v) for k, v in result.data.items() if isinstance(v, (int, float, str)) or v is None]
    html = ("<div class='tablewrap'><table class='meta'>"
            + "".join(f"<tr><th>{escape(k)}</th><td>{escape(_fmt(v))}</td></tr>" for k, v in rows) + "</table></div>")
    return ReportSection(title=step, html=html, tables=list(result.tables.items()))


def _anchor(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "-", text)


# --- the fragment cache ----------------------------------------------------------------------------

_SOURCE_HASHES: dict[str, str] = {}


def _code_hash(fn: Any) -> str:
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


def _plugin_code_key(reg, hook_name: str) -> list[str]:
    """Every implementation of a report hook takes part in the key: a new plugin changes it."""
    impls = getattr(reg.pm.hook, hook_name).get_hookimpls()
    return sorted(f"{i.plugin_name}:{_code_hash(i.function)}" for i in impls)


class FragmentCache:
    """Rendered sections by key, as small JSON files in the store's folder."""

    def __init__(self, folder: Path | None):
        self.folder = folder
        self.hits = 0
        self.misses = 0

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.json"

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


def _fragment_key(*parts: Any) -> str:
    from labfric import figures
    from labfric.store import make_key

    # the code that turns sections into HTML (this module, figures.py) is part of every key
    return make_key("report-fragment", REPORT_FORMAT, __version__, _code_hash(_fragment_key),
                    _code_hash(figures.to_svg), *parts)


def _step_sections(reg, step: StepView) -> list[dict]:
    """The rendered sections of one analysis step: [{title, order, html}] (html: the body)."""
    hook = reg.pm.hook
    result = step.result
    try:
        found = [sec for answer in hook.report_section(step=step.name, analysis=step.analysis, result=result)
                 for sec in _as_sections(answer)]
    except Exception as exc:
        found = [ReportSection(title=step.name, html=f"<p class='warn'>the report section of {escape(step.name)} "
                                                     f"failed: {escape(type(exc).__name__)}: {escape(str(exc))}</p>")]
    if not found:
        found = [_generic_section(step.name, result)]
    out = []
    for k, sec in enumerate(found):
        title = sec.title
        if step.analysis is not None and step.name != step.analysis.name and step.name not in title:
            title = f"{title} — step {step.name}"  # two steps of one analysis stay apart
        body = ""
        if k == 0 and result.warnings:
            # each warning once, in the step's first section (and in the summary)
            body = "".join(f"<p class='warn'>warning: {escape(w)}</p>" for w in dict.fromkeys(result.warnings))
        captions = getattr(step.analysis, "captions", None)
        out.append({"title": title, "order": sec.order, "html": body + _section_body(sec, captions)})
    return out


def _input_sections(reg, inp: InputView) -> list[dict]:
    try:
        sec = reg.pm.hook.report_input_section(input_id=inp.id, measurements=inp.measurements)
    except Exception as exc:
        sec = ReportSection(title=f"Input {inp.id}", order=900,
                            html=f"<p class='warn'>could not show this input: {escape(str(exc))}</p>")
    if sec is None:
        return []
    return [{"title": sec.title, "order": sec.order, "html": _section_body(sec)}]


# --- the page --------------------------------------------------------------------------------------

def _summary_rows(reg, step: StepView) -> list[HeadlineRow]:
    try:
        rows = reg.pm.hook.report_summary(step=step.name, analysis=step.analysis, result=step.result)
    except Exception as exc:
        return [HeadlineRow(label=f"summary failed: {type(exc).__name__}: {exc}")]
    return list(rows or [])


def _value_cell(row: HeadlineRow) -> str:
    if len(row.points) == 1 and row.points[0].at is None:
        return f"<b class='v'>{escape(format_value(row.points[0].value, row.points[0].error))}</b>"
    return ", ".join(f"<b class='v'>{escape(format_value(p.value, p.error))}</b> "
                     f"<span class='at'>({escape(format_at(p.at, row.over_unit))})</span>" for p in row.points)


def _context_table(view: RunView) -> str:
    """Compound, substrate and conditions, one line each: 'temperature 20 °C; pressure 2.6e+05 Pa'."""
    from labfric.headline import unit_of_key

    def item(key: str, value: Any) -> str:
        shown = ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in value) if isinstance(value, list) \
            else (f"{value:g}" if isinstance(value, float) else str(value))
        if key == "name":
            return shown
        label, unit = unit_of_key(key)
        return f"{label.replace('_', ' ')} {shown}{(' ' + unit) if unit else ''}"

    rows = []
    for label, table in (("compound", view.material), ("substrate", view.substrate), ("conditions", view.conditions)):
        if not table:
            continue
        text = "; ".join(item(k, v) for k, v in table.items() if not isinstance(v, dict))
        rows.append(f"<tr><th>{escape(label)}</th><td>{escape(one_unit_spelling(text))}</td></tr>")
    return f"<div class='tablewrap'><table class='meta conditions'>{''.join(rows)}</table></div>" if rows else ""


def build_report_html(view_or_scene, outcome=None, reg=None) -> str:
    """The report of a run. Call as ``build_report_html(view, reg=reg)`` with a ``RunView``, or
    ``build_report_html(scene, outcome, reg)`` for a scene just run."""
    view = view_or_scene if isinstance(view_or_scene, RunView) else view_of_outcome(view_or_scene, outcome)
    t0 = time.perf_counter()
    cache = FragmentCache(view.cache_dir)
    section_code = _plugin_code_key(reg, "report_section")
    input_code = _plugin_code_key(reg, "report_input_section")
    sections: list[tuple[str, dict]] = []  # (anchor, {title, order, html})
    anchors_of_step: dict[str, str] = {}
    for step in view.steps:
        if step.is_read or step.result is None:
            continue
        drawn_by = [_code_hash(step.analysis.report)] if getattr(step.analysis, "report", None) else []
        captions = dict(getattr(step.analysis, "captions", {}) or {})
        key = _fragment_key("step", step.key, step.name, section_code, drawn_by, captions) if step.key else ""
        items = cache.get(key)
        if items is None:
            cache.misses += 1
            items = _step_sections(reg, step)
            cache.put(key, items)
        for k, item in enumerate(items):
            anchor = _anchor(f"step-{step.name}" + (f"-{k + 1}" if k else ""))
            anchors_of_step.setdefault(step.name, anchor)
            sections.append((anchor, item))
    for inp in view.inputs:
        if not inp.measurements:
            continue
        key = _fragment_key("input", inp.key, inp.id, input_code) if inp.key else ""
        items = cache.get(key)
        if items is None:
            cache.misses += 1
            items = _input_sections(reg, inp)
            cache.put(key, items)
        for k, item in enumerate(items):
            sections.append((_anchor(f"input-{inp.id}" + (f"-{k + 1}" if k else "")), item))
    # the summary first, then sections by order (a prediction with a low order leads)
    sections.sort(key=lambda item: item[1]["order"])

    summary_rows, more_rows, warnings = [], [], []
    order_of_step = {}
    for a, item in sections:
        for name, anchor in anchors_of_step.items():
            if anchor == a:
                order_of_step[name] = item["order"]
    shown = [s for s in view.steps if not s.is_read and s.result is not None]
    rank = {name: i for i, name in enumerate(SUMMARY_FIRST)}
    # the prediction first, then the material chain from the DMA to the friction, then the rest
    # (a lab's own analysis whose section asks to lead, order < 10, comes first too)
    plan_index = {s.name: i for i, s in enumerate(view.steps)}
    first_order = min([item["order"] for _, item in sections] + [100])
    leading = {name for name, o in order_of_step.items() if o == first_order and o < 10}
    shown.sort(key=lambda st: (st.name not in leading, rank.get(st.analysis_name, len(rank)), plan_index[st.name]))
    seen_analyses: set[str] = set()
    for step in shown:
        link = anchors_of_step.get(step.name, "")
        rows = _summary_rows(reg, step)
        items = "".join(f"<li><span class='q'>{escape(one_unit_spelling(row.label))}</span> "
                        f"{_value_cell(row)}{(' ' + escape(one_unit_spelling(row.unit))) if row.unit else ''}</li>"
                        for row in rows) or "<li>(no scalar results)</li>"
        row_html = f"<tr><td><a href='#{link}'>{escape(step.name)}</a></td><td><ul class='kv'>{items}</ul></td></tr>"
        # one row per analysis up front (every prediction step); its other steps below, folded
        lead = step.name in leading or step.analysis_name not in seen_analyses
        (summary_rows if lead else more_rows).append(row_html)
        seen_analyses.add(step.analysis_name)
        for w in dict.fromkeys(step.result.warnings):
            warnings.append(f"<li><a href='#{link}'>{escape(step.name)}</a>: {escape(w)}</li>")
    failed = [s for s in view.steps if s.error]
    failed_html = ""
    if failed:
        items = "".join(f"<li><b>{escape(s.name)}</b>: {escape(s.error)}</li>" for s in failed)
        failed_html = f"<h3 class='failed'>Failed or skipped steps ({len(failed)})</h3><ul class='failed'>{items}</ul>"
    warn_html = (f"<details class='warn'><summary class='warn'>Warnings ({len(warnings)})</summary>"
                 f"<ul>{''.join(warnings)}</ul></details>") if warnings else ""
    n_exec = sum(1 for s in view.steps if s.status == "executed")
    n_cached = sum(1 for s in view.steps if s.status == "cached")
    head = ("<tr><th>step</th><th>key results (± standard error or 95 % interval, as each analysis states)"
            "</th></tr>")
    more_html = (f"<details><summary>Key results of the other {len(more_rows)} steps</summary>"
                 f"<div class='tablewrap'><table class='keys'>{head}{''.join(more_rows)}</table></div></details>"
                 if more_rows else "")
    # the prediction's plots lead the page: the first figure of each leading section, beside the table
    lead_figures = [m.group(0) for a, item in sections if item["order"] == first_order and first_order < 10
                    for m in [re.search(r"<figure\b.*?</figure>", item["html"], flags=re.S)] if m]
    lead_html = (f"<div class='leadfigs'>{''.join(lead_figures)}</div>" if lead_figures else "")
    summary = (f"<section id='summary'><h2>Summary</h2>{_context_table(view)}"
               f"<div class='lead'><div class='tablewrap keysbox'><table class='keys'>{head}{''.join(summary_rows)}"
               f"</table></div>{lead_html}</div>{more_html}"
               f"{failed_html}{warn_html}"
               f"<p>Steps: {n_exec} computed, {n_cached} from the results store, {len(failed)} failed or skipped "
               f"(the run table and provenance are at the end).</p></section>")

    body = [f"<section id='{a}'><h2>{escape(one_unit_spelling(item['title']))}</h2>{item['html']}</section>"
            for a, item in sections]
    nav = ["<li><a href='#summary'>Summary</a></li>"]
    nav += [f"<li><a href='#{a}'>{escape(one_unit_spelling(item['title']))}</a></li>" for a, item in sections]
    nav += ["<li><a href='#run'>Run and provenance</a></li>"]

    status_rows = "".join(
        f"<tr><td>{escape(s.name)}</td><td>{escape(s.analysis_name)} {escape(s.version)}</td>"
        f"<td class='{escape(s.status)}'>{escape(s.status)}</td>"
        f"<td class='num'>{'' if s.seconds is None else escape(format_number(float(s.seconds), 3))}</td>"
        f"<td>{escape(s.error)}</td></tr>" for s in view.steps)
    prov_rows = []
    for inp in view.inputs:
        p = inp.measurements[0].provenance if inp.measurements and inp.measurements[0].provenance else None
        prov_rows.append(f"<tr><td>{escape(inp.id)}</td><td>{escape(inp.file)}</td>"
                         f"<td>{escape(inp.reader)} {escape(inp.reader_version)}</td>"
                         f"<td>{escape(json.dumps(inp.options)) if inp.options else ''}</td>"
                         f"<td><code>{escape(p.sha256 if p else '')}</code></td></tr>")
    param_rows = "".join(
        f"<tr><td>{escape(s.name)}</td><td>{escape(k)}</td><td>{escape(_fmt(v) if not isinstance(v, list) else ', '.join(map(_fmt, v)))}</td></tr>"
        for s in view.steps if not s.is_read for k, v in s.params.items() if v is not None)
    end = (f"<details class='end' id='run'><summary>Run: {len(view.steps)} steps, scene {escape(view.scene_path)}"
           f"</summary><div class='tablewrap'><table><tr><th>step</th><th>by</th><th>status</th><th>s</th>"
           f"<th>message</th></tr>{status_rows}</table></div></details>"
           f"<details class='end' id='provenance'><summary>Provenance: input files and parameters</summary>"
           f"<div class='tablewrap'><table><tr><th>input</th><th>file</th><th>reader</th><th>options</th>"
           f"<th>sha256</th></tr>{''.join(prov_rows)}</table></div>"
           f"<div class='tablewrap'><table><tr><th>step</th><th>parameter</th><th>value</th></tr>{param_rows}"
           f"</table></div></details>")
    now = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    view.stats.update(sections_rendered=cache.misses, sections_from_cache=cache.hits,
                      html_s=time.perf_counter() - t0)
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>labfric report: {escape(view.scene_name)}</title><style>{CSS}</style>"
            f"<script>{PRINT_JS}</script></head><body><header><h1>{escape(view.scene_name)}</h1>"
            f"<p>labfric {__version__} · {now}</p></header><nav><ul>{''.join(nav)}</ul></nav>"
            f"<main>{summary}{''.join(body)}{end}</main></body></html>")


# --- the files -------------------------------------------------------------------------------------

def summaries_of(view: RunView, reg) -> dict[str, list[HeadlineRow]]:
    return {s.name: _summary_rows(reg, s) for s in view.steps if not s.is_read and s.result is not None}


def _workbook_key(view: RunView) -> str:
    """What the workbook shows: every step's key and status and the scene's tables."""
    from labfric.store import make_key

    import labfric.workbook as wbmod

    return make_key("workbook", REPORT_FORMAT, __version__, _code_hash(wbmod.write_workbook), view.scene_name,
                    view.scene_path, view.material, view.substrate, view.conditions,
                    [(s.name, s.key, _outcome_word(s.status), s.error) for s in view.steps])


def _outcome_word(status: str) -> str:
    """What the workbook says of a step: computed now or taken from the store is the same result."""
    return "ok" if status in ("executed", "cached") else status


def write_report_files(out_dir: Path, view: RunView, reg, progress=None) -> list[Path]:
    """report.html and results.xlsx of a run view (the workbook is copied from the cache when the
    run is the same as one already written)."""
    import shutil

    from labfric.workbook import write_workbook

    out_dir = Path(out_dir)
    written = []
    t0 = time.perf_counter()
    if progress:
        progress("writing report.html")
    written.append(write_text(out_dir / "report.html", build_report_html(view, reg=reg)))
    t1 = time.perf_counter()
    if progress:
        progress("writing results.xlsx")
    path = out_dir / "results.xlsx"
    cached = view.cache_dir / "workbooks" / f"{_workbook_key(view)}.xlsx" if view.cache_dir else None
    if cached is not None and cached.is_file():
        with atomic_path(path) as tmp:
            shutil.copyfile(cached, tmp)
        view.stats["workbook_from_cache"] = True
    else:
        write_workbook(path, view, summaries_of(view, reg), cache_dir=view.cache_dir)
        view.stats["workbook_from_cache"] = False
        if cached is not None:
            try:
                with atomic_path(cached) as tmp:
                    shutil.copyfile(path, tmp)
            except OSError:
                pass
    written.append(path)
    view.stats.update(report_html_s=t1 - t0, workbook_s=time.perf_counter() - t1)
    return written


def write_scene_outputs(out_dir: Path, scene, outcome, reg, report: bool = True, progress=None) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    if report:
        view = view_of_outcome(scene, outcome)
        written += write_report_files(out_dir, view, reg, progress=progress)
        outcome.report_stats = dict(view.stats)
    written.append(write_text(out_dir / "results.json", json.dumps(outcome.results_json, indent=2,
                                                                   ensure_ascii=False)))
    return written


def rebuild_report(results_path: Path, out_dir: Path | None, reg, progress=None) -> tuple[list[Path], RunView]:
    """``labfric report RESULTS.json [--out DIR]``: report.html and results.xlsx again, from the
    stored results (nothing is recomputed)."""
    results_path = Path(results_path)
    view = view_of_results_json(results_path, reg)
    out = Path(out_dir) if out_dir else results_path.parent
    out.mkdir(parents=True, exist_ok=True)
    return write_report_files(out, view, reg, progress=progress), view


def write_analysis_outputs(out_dir: Path, analysis, result: Result) -> list[Path]:
    """``labfric analyze --out DIR``: result.json, one CSV per table, PNG and SVG per figure."""
    from labfric.figures import to_png, to_svg
    from labfric.fsutil import write_bytes

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [write_text(out_dir / "result.json", json.dumps(result.to_json(), indent=2, ensure_ascii=False))]
    for name, frame in result.tables.items():
        path = out_dir / f"{_file_name(name)}.csv"
        with atomic_path(path) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.10g")
        written.append(path)
    if analysis.plot is not None:
        for name, fig in (analysis.plot(result) or {}).items():
            written.append(write_bytes(out_dir / f"{_file_name(name)}.png", to_png(fig)))
            written.append(write_text(out_dir / f"{_file_name(name)}.svg", to_svg(fig)))
    return written


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "table"


def text_summary(analysis, result: Result, rows: list[HeadlineRow] | None = None) -> str:
    """``labfric analyze`` in text mode: the headline numbers, then the warnings."""
    if rows is None:
        from labfric.headline import headline_rows

        rows = headline_rows(analysis, result)
    lines = [f"{analysis.name} (v{analysis.version}):"]
    lines += [f"  {one_unit_spelling(row.text())}" for row in rows]
    if not rows:
        lines.append("  (no scalar results; --json prints everything)")
    for w in dict.fromkeys(result.warnings):
        lines.append(f"  warning: {w}")
    return "\n".join(lines)
