"""Running a scene: plan it (``labfric.run.plan``), check the outputs can be written, execute the
plan against the results store (``labfric.run.execute``), write results.json and the report
(``labfric.report``). A ``[sweep]`` scene runs every variant (``labfric.run.sweep``).
"""

from __future__ import annotations

import time
from pathlib import Path

from labfric.fsutil import check_run_outputs
from labfric.run.execute import execute_plans
from labfric.run.outcome import Outcome, results_json
from labfric.run.plan import plan_scene, plan_status
from labfric.run.progress import Progress
from labfric.run.sweep import run_sweep


def run_scene(reg, scene_path, out: str | None = None, only: list[str] | None = None, plan_only: bool = False,
              store_path: str | None = None, report: bool = True, progress: bool = True,
              jobs: int | None = None, scheduler: str | None = None):
    """Run a scene (a ``[sweep]`` scene runs every variant: ``run_sweep``). ``jobs``: processes for
    independent steps (default: the machine's cores; 1 = in this process); ``scheduler``: a Dask
    scheduler address (or 'local') instead of the local processes."""
    from labfric.run.scene import read_scene_toml, scene_from_toml
    from labfric.run.store import ResultStore

    t_start = time.perf_counter()
    raw = read_scene_toml(scene_path)
    if raw.get("sweep"):
        return run_sweep(reg, scene_path, raw, out=out, only=only, plan_only=plan_only, store_path=store_path,
                         report=report, progress=progress, jobs=jobs, scheduler=scheduler)
    scene = scene_from_toml(raw, scene_path)
    plan = plan_scene(reg, scene, only)
    out_dir = Path(out) if out else (scene.out_dir or Path("labfric-out"))
    store_file = Path(store_path) if store_path else (scene.store or out_dir / "labfric-store.sqlite")
    outcome = Outcome(plan=plan, store_path=store_file)
    if plan_only:
        plan_status(store_file, [outcome])
        return outcome

    check_run_outputs(out_dir, store_file, report, bool(store_path or scene.store),
                   [i.file for i in scene.inputs] + [scene.path])
    store = ResultStore(store_file)
    bar = Progress(len(plan.steps), progress)
    t_steps, cpu_steps = time.perf_counter(), time.process_time()
    early = None
    try:
        if report:
            from labfric.report.early import EarlyDrawing

            # the report's warm-up and the sections of finished steps, on cores the steps leave idle
            early = EarlyDrawing(reg, scene, outcome)
        (keys,) = execute_plans(reg, store, [(plan, scene, outcome)], jobs=jobs, scheduler=scheduler, bar=bar,
                                when_idle=early)
        drawn = early.finish() if early is not None else None
        outcome.timing["steps_s"] = time.perf_counter() - t_steps
        outcome.timing["steps_cpu_s"] = time.process_time() - cpu_steps  # this process only (not the workers)
        outcome.results_json = results_json(scene, plan, outcome, keys)
        from labfric.report.files import cpu_seconds, write_scene_outputs

        t_report, cpu_report = time.perf_counter(), cpu_seconds()
        bar.step("")
        outcome.written = write_scene_outputs(out_dir, scene, outcome, reg, report=report, progress=bar.say,
                                              drawn=drawn, sheets=early.sheets if early is not None else None)
        if early is not None:
            outcome.report_stats.update(early.stats())
        outcome.timing["report_s"] = time.perf_counter() - t_report
        # CPU time too (with the drawing workers'): on a shared machine the wall time says more
        # about the neighbours
        outcome.timing["report_cpu_s"] = cpu_seconds() - cpu_report
    finally:
        if early is not None:
            early.finish()  # a run that failed ends its drawing process too
        bar.close()
        store.close()
    outcome.timing["total_s"] = time.perf_counter() - t_start
    outcome.timing["setup_s"] = t_steps - t_start
    return outcome



def _early_part(stats: dict) -> str:
    """', 60 of them while the steps ran (CPU 5.1 s)': sections drawn on the cores the steps left idle."""
    n = stats.get("sections_drawn_early", 0)
    return f", {n} of them while the steps ran (CPU {stats.get('early_cpu_s', 0):.1f} s)" if n else ""


def timing_line(outcome: Outcome) -> str:
    """'steps 42.1 s (3 computed, 13 from the store); report 4.2 s: html 3.1 s (5 sections drawn,
    21 from cache), workbook 1.1 s'; sections drawn while the steps ran are counted among those
    drawn, with their CPU time (not part of the report's CPU)."""
    t, r = outcome.timing, outcome.report_stats
    line = (f"timing: total {t.get('total_s', 0):.1f} s; plan {t.get('setup_s', 0):.1f} s; "
            f"steps {t.get('steps_s', 0):.1f} s ({len(outcome.executed)} computed, {len(outcome.cached)} from the store)")
    if r:
        line += (f"; report {t.get('report_s', 0):.1f} s (CPU {t.get('report_cpu_s', 0):.1f} s): "
                 f"html {r.get('report_html_s', 0):.1f} s "
                 f"({r.get('sections_rendered', 0)} sections drawn{_early_part(r)}, "
                 f"{r.get('sections_from_cache', 0)} from cache), "
                 f"workbook {r.get('workbook_s', 0):.1f} s{' (from cache)' if r.get('workbook_from_cache') else ''}")
    return line
