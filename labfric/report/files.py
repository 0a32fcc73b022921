"""The files of a run: report.html and results.xlsx (the workbook copied from the cache when the run
is the same as one already written), results.json, and ``labfric analyze --out``'s result.json,
CSV tables and figures. All files are written atomically.
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from labfric import __version__
from labfric.analysis import Result
from labfric.fsutil import atomic_path, write_text
from labfric.report.cache import code_hash
from labfric.report.headline import HeadlineRow
from labfric.report.page import build_report_html, summary_rows_of
from labfric.report.sections import REPORT_FORMAT
from labfric.report.view import RunView, view_of_outcome, view_of_results_json

def cpu_seconds() -> float:
    """CPU time of this process and of its children that ended (the report's drawing workers)."""
    try:
        import resource

        child = resource.getrusage(resource.RUSAGE_CHILDREN)
        return time.process_time() + child.ru_utime + child.ru_stime
    except (ImportError, OSError):
        return time.process_time()


def summaries_of(view: RunView, reg) -> dict[str, list[HeadlineRow]]:
    return {s.name: summary_rows_of(reg, s) for s in view.steps if not s.is_read and s.result is not None}


def _workbook_key(view: RunView) -> str:
    """What the workbook shows: every step's key and status and the scene's tables."""
    from labfric.run.keys import make_key

    import labfric.report.workbook as wbmod

    return make_key("workbook", REPORT_FORMAT, __version__, code_hash(wbmod.write_workbook), view.scene_name,
                    view.scene_path, view.material, view.substrate, view.conditions,
                    [(s.name, s.key, s.outcome, s.error) for s in view.steps])


def write_report_files(out_dir: Path, view: RunView, reg, progress=None,
                       drawn: dict[str, list[dict]] | None = None, sheets: dict | None = None) -> list[Path]:
    """report.html and results.xlsx of a run view (the workbook is copied from the cache when the
    run is the same as one already written); ``drawn``: sections drawn already, by fragment key,
    ``sheets``: workbook sheets made already (``labfric.report.early``)."""
    import shutil

    from labfric.report.workbook import write_workbook

    out_dir = Path(out_dir)
    written = []
    t0, cpu0 = time.perf_counter(), cpu_seconds()
    if progress:
        progress("writing report.html")
    written.append(write_text(out_dir / "report.html", build_report_html(view, reg=reg, drawn=drawn)))
    t1 = time.perf_counter()
    view.stats["report_html_cpu_s"] = cpu_seconds() - cpu0
    if progress:
        progress("writing results.xlsx")
    path = out_dir / "results.xlsx"
    cached = view.cache_dir / "workbooks" / f"{_workbook_key(view)}.xlsx" if view.cache_dir else None
    if cached is not None and cached.is_file():
        with atomic_path(path) as tmp:
            shutil.copyfile(cached, tmp)
        view.stats["workbook_from_cache"] = True
    else:
        write_workbook(path, view, summaries_of(view, reg), cache_dir=view.cache_dir, prepared=sheets)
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


def write_scene_outputs(out_dir: Path, scene, outcome, reg, report: bool = True, progress=None,
                        drawn: dict[str, list[dict]] | None = None, sheets: dict | None = None) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    if report:
        view = view_of_outcome(scene, outcome)
        written += write_report_files(out_dir, view, reg, progress=progress, drawn=drawn, sheets=sheets)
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
    from labfric.report.figures import to_png, to_svg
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
