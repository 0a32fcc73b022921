"""The report page (report.html): one self-contained HTML file of a run view.

The report answers first: a summary (compound, substrate, conditions, the key result of every
step with its uncertainty and a link to its section, failed steps, warnings), then the sections
by their ``order``, then the run table and the provenance, collapsed. It is one HTML file with
every figure inlined as SVG and no external resource, so it opens in any browser with no network.
Sections come from the ``report_section`` hook (each analysis' ``report(result)``), summary lines
from ``report_summary`` (each analysis' ``headline``), input views from ``report_input_section``.

Rendering figures is what costs: each step's rendered sections come from the fragment cache
(``labfric.report.cache``) when neither the step's key nor the code that draws it changed.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import re
import sys
import time
from html import escape
from typing import Any

from labfric import __version__
from labfric.report.cache import FragmentCache, code_hash, plugin_code_key
from labfric.report.figures import unique_svg_ids
from labfric.report.headline import HeadlineRow, format_at, format_number, format_value, one_unit_spelling
from labfric.report.sections import anchor_id, cell_text, fragment_key, input_sections, step_sections
from labfric.report.view import RunView, StepView, view_of_outcome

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
.leadfigs figure{margin:8px 0}
table{border-collapse:collapse;font-size:12.5px;margin:8px 0}
td,th{border:1px solid #dde3ea;padding:3px 8px;text-align:left;vertical-align:top;
  overflow-wrap:normal;word-break:normal;hyphens:none}
details.sec{background:#fff;border:1px solid #dde3ea;border-radius:6px;margin:6px 0;padding:0 18px;max-width:100%}
details.sec>summary{cursor:pointer;padding:7px 0;list-style-position:outside}
details.sec>summary h2{display:inline;font-size:16px;border:none;padding:0;margin:0}
details.sec[open]{padding-bottom:14px} details.sec[open]>summary{border-bottom:1px solid #e3e8ee;margin-bottom:6px}
details.sec>summary .n{color:#46505c;font-size:12.5px;font-weight:400;margin-left:8px}
ul.warn{color:#a60;margin:6px 0;padding-left:20px}
th{background:#f2f5f8;font-weight:600} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
table.meta th{width:180px} figure{margin:10px 0;max-width:100%} figcaption{font-size:12.5px;color:#444}
.failed{color:#a11} .cached{color:#2b6} .executed{color:#25a} .warn{color:#a60} .skipped{color:#a11}
.svgwrap{max-width:100%;overflow:hidden} .svgwrap svg{max-width:100%;height:auto;display:block}
#summary .conditions td,#summary .conditions th{font-size:13px}
@media print{
  body{background:#fff;font-size:11pt} header{background:#fff;color:#000;padding:0 0 8px;border-bottom:1px solid #000}
  nav{display:none} main,header{padding:0;max-width:none;margin-left:0}
  section,details.end,details.sec{border:none;padding:0;margin:0 0 12px}
  details.sec>summary{list-style:none} details.sec>summary h2{font-size:14pt}
  section{break-before:auto} figure,table{break-inside:avoid} h2{break-after:avoid}
  .svgwrap svg{max-height:20cm} a{color:#000;text-decoration:none}
}
"""

#: closed <details> would print closed: open them for printing
PRINT_JS = ("window.addEventListener('beforeprint',function(){document.querySelectorAll('details')"
            ".forEach(function(d){d.open=true})});"
            # a link to a collapsed section (the table of contents, the summary) opens it
            "function labfricOpen(){var t=location.hash&&document.getElementById(location.hash.slice(1));"
            "if(t&&t.tagName==='DETAILS'){t.open=true;t.scrollIntoView();}}"
            "window.addEventListener('hashchange',labfricOpen);window.addEventListener('load',labfricOpen);")



def summary_rows_of(reg, step: StepView) -> list[HeadlineRow]:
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
    from labfric.report.headline import unit_of_key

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
        if label == "substrate":
            others = [name for name in _substrates_of(view) if name not in text]
            text = "; ".join([text] + others) if others else text
            label = "substrates" if others else label
        rows.append(f"<tr><th>{escape(label)}</th><td>{escape(one_unit_spelling(text))}</td></tr>")
    return f"<div class='tablewrap'><table class='meta conditions'>{''.join(rows)}</table></div>" if rows else ""


#: what the section-drawing workers inherit (the registry and the jobs): set just before the pool
#: forks, so nothing is pickled on the way in, only the HTML on the way out
_DRAW_STATE: list = []
#: below this many sections a pool's start-up costs more than it saves
POOL_MIN_SECTIONS = 4


def _draw_one(job) -> list[dict]:
    from labfric.report.shortcuts import building_shortcuts

    reg, kind, obj = job
    with building_shortcuts():  # the plugins' figures built with the report's shortcuts too
        return step_sections(reg, obj) if kind == "step" else input_sections(reg, obj)


#: a drawing worker collects its garbage (figures are reference cycles) once per this many sections
COLLECT_EVERY_SECTIONS = 16
_SECTIONS_DRAWN = [0]


def _draw_collecting(job) -> list[dict]:
    """``_draw_one`` in a drawing process whose collector is off (``_quiet_worker``): its garbage
    collected once per ``COLLECT_EVERY_SECTIONS`` sections."""
    import gc

    try:
        return _draw_one(job)
    finally:
        _SECTIONS_DRAWN[0] += 1
        if _SECTIONS_DRAWN[0] % COLLECT_EVERY_SECTIONS == 0:
            gc.collect()


def _draw_in_worker(index: int) -> list[dict]:
    reg, jobs = _DRAW_STATE[0]
    return _draw_collecting((reg,) + tuple(jobs[index]))


def report_workers() -> int:
    """Processes that draw a first report's sections: ``LABFRIC_REPORT_WORKERS``, else up to 4 by
    the machine's cores (1: draw in this process)."""
    from labfric.errors import UsageError

    value = os.environ.get("LABFRIC_REPORT_WORKERS", "").strip()
    if value:
        try:
            n = int(value)
        except ValueError:
            raise UsageError(f"LABFRIC_REPORT_WORKERS must be a whole number, not {value!r}") from None
        return max(1, n)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(4, cores))


def draw_sections(reg, jobs: list[tuple[str, Any]]) -> list[list[dict]]:
    """The rendered sections of each (kind, step or input) job. Drawing the figures is 90 % of a first
    report; on Linux the jobs are drawn by forked worker processes (each inherits the registry and
    the results, and sends back HTML), one job at a time so that a slow section does not hold up
    the others. Elsewhere, with one core, or for a few sections, they are drawn here."""
    import multiprocessing as mp

    workers = min(report_workers(), len(jobs))
    # fork only on Linux: macOS offers it but its system libraries are not safe after a fork
    if workers < 2 or len(jobs) < POOL_MIN_SECTIONS or not sys.platform.startswith("linux"):
        return [_draw_one((reg, kind, obj)) for kind, obj in jobs]
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    import gc

    warm_matplotlib()  # once here, not once per worker
    _DRAW_STATE[:] = [(reg, jobs)]
    # what the workers inherit is frozen: their collections neither scan it nor touch its pages
    # (which a fork shares until written); a worker collects once per COLLECT_EVERY_SECTIONS
    # sections instead of whenever matplotlib's many small objects trigger it (5 % of the CPU of
    # drawing the demo, measured in turns with the old code; a worker's peak memory 130 -> 159 MB)
    gc.freeze()
    try:
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("fork"),
                                 initializer=_quiet_worker) as pool:
            return list(pool.map(_draw_in_worker, range(len(jobs)), chunksize=1))
    except (BrokenProcessPool, OSError, RuntimeError):
        # a worker died (memory, a signal): draw here, the report is still written
        return [_draw_one((reg, kind, obj)) for kind, obj in jobs]
    finally:
        gc.unfreeze()
        _DRAW_STATE.clear()


_WARM: list = []  # True once matplotlib is warm in this process
_LABELS_WARM: list = []  # one True per axis of _LABEL_AXES whose tick labels are parsed


def warm_matplotlib() -> None:
    """Import matplotlib, its SVG backend and its fonts, build the mathtext grammar and parse the
    log tick labels of the common decades (``COMMON_DECADES``), before the workers fork: each
    inherits them (and the shared text caches) instead of paying for them. The demo's two workers
    each parsed those labels for themselves (about 40 parses each, 7 ms apiece); parsed here once
    (0.2 s), the report's CPU falls by about that much and its wall time stays (what the parent
    spends the workers no longer do). Once per process (0.55 s on the shared 2-core machine, and
    the labels, before the workers can start): a caller with idle time before the report (a run
    waiting for its step workers, in its main thread: a thread importing while a pool forks could
    hand the child a held import lock) may call it earlier."""
    if _WARM:
        return
    _warm_matplotlib()
    _WARM.append(True)


def warm_report_drawing() -> None:
    """``warm_matplotlib`` and then the log-axis tick labels ($10^{k}$ for k from -20 to 12, the
    labels of most report figures) parsed once into the shared mathtext and text-extent caches
    (``labfric.report.figures``), so that the forked drawing workers inherit them instead of each
    parsing its own (81 parses, 0.67 s of CPU in one process for the demo). For a caller with idle
    time before the report, a run waiting for its step workers (``labfric.run.runner``). The
    report's own path parses only the decades both drawing workers ask for (``COMMON_DECADES``, in
    ``warm_matplotlib``): the whole range there would put more parsing in front of the fork than
    the workers save (measured in ``labfric.report.shortcuts_text``)."""
    while not warm_report_drawing_part():
        pass


#: the log axes whose tick labels warm_report_drawing parses, one per part: (x, y) of their lower
#: left corner; four decades per axis, each labelled
_LABEL_AXES = tuple((10.0 ** (-20 + 8 * i), 10.0 ** (-16 + 8 * i)) for i in range(4))


def report_drawing_warm() -> bool:
    """Whether ``warm_report_drawing`` is done in this process."""
    return bool(_WARM) and len(_LABELS_WARM) >= len(_LABEL_AXES)


def warm_report_drawing_part() -> bool:
    """One part of ``warm_report_drawing`` (matplotlib, then the tick labels of one axis at a time:
    0.55 s, then about 0.17 s each), True once all are done: a run does one part at a time, each
    begun in an idle moment (``labfric.report.early``), so that the warm-up takes no core a step
    could use for long."""
    if not _WARM:
        warm_matplotlib()
        return False
    if len(_LABELS_WARM) >= len(_LABEL_AXES):
        return True
    from matplotlib.figure import Figure
    from matplotlib.ticker import LogLocator

    from labfric.report.figures import to_svg

    x, y = _LABEL_AXES[len(_LABELS_WARM)]
    fig = Figure(figsize=(2, 4))
    ax = fig.subplots()
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x, x * 1e4)
    ax.set_ylim(y, y * 1e4)
    for axis in (ax.xaxis, ax.yaxis):   # a label at every decade, however short the axis
        axis.set_major_locator(LogLocator(numticks=10))
    to_svg(fig)
    _LABELS_WARM.append(True)
    return len(_LABELS_WARM) >= len(_LABEL_AXES)


#: the decades whose log tick labels ("$10^{-3}$") both drawing workers of the demo's first report
#: parsed, each for itself: parsed once in warm_matplotlib instead (measured in the module
#: docstring of ``labfric.report.shortcuts_text``)
COMMON_DECADES = range(-16, 9)


def _warm_matplotlib() -> None:
    import io

    from matplotlib.backends import backend_svg
    from matplotlib.figure import Figure

    from labfric.report.figures import shared_text_caches, to_svg

    fig = Figure(figsize=(2, 2))
    ax = fig.subplots()
    ax.set_xscale("log")
    ax.plot([1e-2, 1e2], [1, 2])
    to_svg(fig)
    # the common log tick labels as the formatter writes them, with a tick label's font, into the
    # shared mathtext and extent caches under the keys the drawing asks them by: the extent (the
    # SVG renderer measures at 100 pt and scales) and the glyphs at the label's own size
    label = ax.xaxis.get_major_ticks()[0].label1
    strings = ax.xaxis.get_major_formatter().format_ticks([10.0 ** k for k in COMMON_DECADES])
    with shared_text_caches():
        renderer = backend_svg.RendererSVG(100, 100, io.StringIO())
        prop = label.get_fontproperties()
        for s in strings:
            renderer.get_text_width_height_descent(s, prop, ismath=True)
            renderer._text2path.mathtext_parser.parse(s, 72, prop)


def _quiet_worker() -> None:
    """A drawing worker ends with its parent (the parent-death signal on Linux) and writes nothing to
    the terminal: a lock on stderr held by another thread of the parent when it forked (a progress
    line being written) would never be released in the child, so a warning printed there could
    hang it; the figures' warnings are matplotlib's layout notes, which the report does not show."""
    import gc
    import signal
    import warnings

    gc.disable()  # collected once per COLLECT_EVERY_SECTIONS sections (_draw_in_worker)
    warnings.simplefilter("ignore")
    sys.stdout = sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 (the worker's life)

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass


def _path_html(file: str, scene_path: str) -> str:
    """An input's path for a table cell: relative to the scene's folder where it lies below it (the
    full path is in the title), and free to wrap after each '/' (a site-packages path is one
    unbreakable word otherwise)."""
    from pathlib import PurePath

    path, shown = PurePath(file), str(file)
    try:
        shown = str(path.relative_to(PurePath(scene_path).parent))
    except ValueError:
        pass
    return f"<span title='{escape(str(file))}'>" + "/<wbr>".join(escape(part) for part in shown.split("/")) + "</span>"


def _substrates_of(view: RunView) -> list[str]:
    """The substrates the steps ran on, by name: a measured profile is named by its input
    ('granite: measured profile profilometer_gwyddion.txt'), not by the file alone."""
    from pathlib import PurePath

    by_file = {PurePath(inp.file).name: inp.id for inp in view.inputs}
    names: list[str] = []
    for step in view.steps:
        data = step.result.data if step.result is not None and not step.is_read else {}
        value = data.get("substrate") if isinstance(data, dict) else None
        if not isinstance(value, str) or not value:
            continue
        if value.startswith("measurement "):
            file = value[len("measurement "):].strip()
            value = f"{by_file[file]}: measured profile {file}" if file in by_file else f"measured profile {file}"
        if value not in names:
            names.append(value)
    return names


def planned_sections(view: RunView, reg) -> list[tuple[str, Any, str]]:
    """The page's sections to show, as (kind, step or input, fragment key): a finished analysis
    step ('step') and a read input ('input'), in plan order. A section depends only on its own step's
    result or input's measurements (and the code that draws it), which its key covers."""
    section_code = plugin_code_key(reg, "report_section")
    input_code = plugin_code_key(reg, "report_input_section")
    planned: list[tuple[str, Any, str]] = []
    for step in view.steps:
        if step.is_read or step.result is None:
            continue
        drawn_by = [code_hash(step.analysis.report)] if getattr(step.analysis, "report", None) else []
        captions = dict(getattr(step.analysis, "captions", {}) or {})
        key = fragment_key("step", step.key, step.name, section_code, drawn_by, captions) if step.key else ""
        planned.append(("step", step, key))
    for inp in view.inputs:
        if inp.measurements:
            planned.append(("input", inp, fragment_key("input", inp.key, inp.id, input_code) if inp.key else ""))
    return planned


def _sections_of(view: RunView, reg, drawn: dict[str, list[dict]] | None = None
                 ) -> tuple[list[tuple[str, dict]], dict[str, str], FragmentCache]:
    """Every section of the page as (anchor, {title, order, html}), from ``drawn`` (sections a run
    drew while its steps computed, by fragment key: ``labfric.report.early``), the fragment cache,
    or drawn now (in worker processes); the anchor of each step's first section; the cache's counts."""
    cache = FragmentCache(view.cache_dir)
    drawn = drawn or {}
    # which sections are in the fragment cache, and which must be drawn (the cost of a first report)
    planned = planned_sections(view, reg)
    found = [drawn.get(key) if key in drawn else cache.get(key) for _, _, key in planned]
    early = [key for _, _, key in planned if key in drawn]
    for key in early:
        cache.put(key, drawn[key])
    missing = [i for i, items in enumerate(found) if items is None]
    cache.misses += len(missing) + len(early)
    view.stats["sections_drawn_early"] = len(early)
    for i, items in zip(missing, draw_sections(reg, [planned[i][:2] for i in missing])):
        found[i] = items
        cache.put(planned[i][2], items)
    sections: list[tuple[str, dict]] = []  # (anchor, {title, order, html})
    anchors_of_step: dict[str, str] = {}
    for (kind, obj, _), items in zip(planned, found):
        for k, item in enumerate(items):
            name = f"step-{obj.name}" if kind == "step" else f"input-{obj.id}"
            anchor = anchor_id(name + (f"-{k + 1}" if k else ""))
            if kind == "step":
                anchors_of_step.setdefault(obj.name, anchor)
            sections.append((anchor, item))
    return sections, anchors_of_step, cache


def build_report_html(view_or_scene, outcome=None, reg=None, drawn: dict[str, list[dict]] | None = None) -> str:
    """The report of a run. Call as ``build_report_html(view, reg=reg)`` with a ``RunView``, or
    ``build_report_html(scene, outcome, reg)`` for a scene just run. ``drawn``: sections already
    drawn, by fragment key (a run's sections drawn while its steps computed)."""
    view = view_or_scene if isinstance(view_or_scene, RunView) else view_of_outcome(view_or_scene, outcome)
    t0 = time.perf_counter()
    sections, anchors_of_step, cache = _sections_of(view, reg, drawn)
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
        rows = summary_rows_of(reg, step)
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
    # analysis steps only, as the run's own progress counts them (input files are counted apart)
    n_exec = sum(1 for s in view.steps if s.status == "executed" and not s.is_read)
    n_cached = sum(1 for s in view.steps if s.status == "cached" and not s.is_read)
    head = ("<tr><th>step</th><th>key results (± standard error or 95 % interval, as each analysis states)"
            "</th></tr>")
    more_html = (f"<details><summary>Key results of the other {len(more_rows)} steps</summary>"
                 f"<div class='tablewrap'><table class='keys'>{head}{''.join(more_rows)}</table></div></details>"
                 if more_rows else "")
    # the prediction's plots lead the page: the first figure of each leading section, beside the table
    # (and its first table: the prediction's error per condition, with what each error measures)
    lead = [item["html"] for a, item in sections if item["order"] == first_order and first_order < 10]
    lead_figures = [m.group(0) for html in lead for m in [re.search(r"<figure\b.*?</figure>", html, flags=re.S)] if m]
    lead_tables = [m.group(0) for html in lead
                   for m in [re.search(r"<h3>[^<]*</h3><div class='tablewrap'><table>.*?</table></div>", html,
                                       flags=re.S)] if m]
    lead_html = (f"<div class='leadfigs'>{''.join(f + t for f, t in zip(lead_figures, lead_tables + [''] * 9))}</div>"
                 if lead_figures else "")
    n_reads = sum(1 for s in view.steps if s.is_read)
    reads_fresh = sum(1 for s in view.steps if s.is_read and s.status == "executed")
    summary = (f"<section id='summary'><h2>Summary</h2>{_context_table(view)}"
               f"<div class='tablewrap'><table class='keys'>{head}{''.join(summary_rows)}"
               f"</table></div>{lead_html}{more_html}"
               f"{failed_html}{warn_html}"
               f"<p>Analysis steps: {n_exec} computed, {n_cached} from the results store, {len(failed)} failed or "
               f"skipped; {n_reads} input files ({reads_fresh} read now, {n_reads - reads_fresh} from the store). "
               f"Every section below is folded: open it from its title or the contents; the run table and the "
               f"provenance are at the end.</p></section>")

    body = [f"<details class='sec' id='{a}'><summary><h2>{escape(one_unit_spelling(item['title']))}</h2>"
            f"{_counts(item['html'])}</summary>{item['html']}</details>" for a, item in sections]
    nav = ["<li><a href='#summary'>Summary</a></li>"]
    nav += [f"<li><a href='#{a}'>{escape(one_unit_spelling(item['title']))}</a></li>" for a, item in sections]
    nav += ["<li><a href='#run'>Run and provenance</a></li>"]

    end = _run_and_provenance(view)
    now = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    view.stats.update(sections_rendered=cache.misses, sections_from_cache=cache.hits,
                      html_s=time.perf_counter() - t0)
    return unique_svg_ids(f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>labfric report: {escape(view.scene_name)}</title><style>{CSS}</style>"
            f"<script>{PRINT_JS}</script></head><body><header><h1>{escape(view.scene_name)}</h1>"
            f"<p>labfric {__version__} · {now}</p></header><nav><ul>{''.join(nav)}</ul></nav>"
            f"<main>{summary}{''.join(body)}{end}</main></body></html>")


def _counts(html: str) -> str:
    """What a folded section holds, beside its title: '3 figures, 2 tables, 1 warning'."""
    parts = []
    warned = html[:html.index("</ul>")].count("<li>") if html.startswith("<ul class='warn'>") else 0
    for word, n in (("figure", html.count("<figure>")), ("table", html.count("<table")), ("warning", warned)):
        if n:
            parts.append(f"{n} {word}{'s' if n != 1 else ''}")
    return f"<span class='n'>{', '.join(parts)}</span>" if parts else ""


def _run_and_provenance(view: RunView) -> str:
    """The end of the page, collapsed: the run table (status, time, message per step) and the
    provenance (input files with reader and sha256, every parameter of every step)."""
    status_rows = "".join(
        f"<tr><td>{escape(s.name)}</td><td>{escape(s.analysis_name)} {escape(s.version)}</td>"
        f"<td class='{escape(s.status)}'>{escape(s.status)}</td>"
        f"<td class='num'>{'' if s.seconds is None else escape(format_number(float(s.seconds), 3))}</td>"
        f"<td>{escape(s.error)}</td></tr>" for s in view.steps)
    prov_rows = []
    for inp in view.inputs:
        p = inp.measurements[0].provenance if inp.measurements and inp.measurements[0].provenance else None
        prov_rows.append(f"<tr><td>{escape(inp.id)}</td><td>{_path_html(inp.file, view.scene_path)}</td>"
                         f"<td>{escape(inp.reader)} {escape(inp.reader_version)}</td>"
                         f"<td>{escape(json.dumps(inp.options)) if inp.options else ''}</td>"
                         f"<td><code>{escape(p.sha256 if p else '')}</code></td></tr>")
    param_rows = "".join(
        f"<tr><td>{escape(s.name)}</td><td>{escape(k)}</td><td>{escape(cell_text(v) if not isinstance(v, list) else ', '.join(map(cell_text, v)))}</td></tr>"
        for s in view.steps if not s.is_read for k, v in s.params.items() if v is not None)
    end = (f"<details class='end' id='run'><summary>Run: {len(view.steps)} steps, scene {escape(view.scene_path)}"
           f"</summary><div class='tablewrap'><table><tr><th>step</th><th>by</th><th>status</th><th>s</th>"
           f"<th>message</th></tr>{status_rows}</table></div></details>"
           f"<details class='end' id='provenance'><summary>Provenance: input files and parameters</summary>"
           f"<div class='tablewrap'><table><tr><th>input</th><th>file</th><th>reader</th><th>options</th>"
           f"<th>sha256</th></tr>{''.join(prov_rows)}</table></div>"
           f"<div class='tablewrap'><table><tr><th>step</th><th>parameter</th><th>value</th></tr>{param_rows}"
           f"</table></div></details>")
    return end
