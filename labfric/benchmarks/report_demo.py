"""Writing the demo's report: the first run, a fully cached rerun, and a rerun after one change.

The demo scene (``sample_data/scene.toml``, copied to a temporary folder so that nothing bundled is
touched) is run three times into one output folder: first from an empty store, then unchanged
(every step and every report section from the store), then with one parameter of one step
changed (``wilhelmy``'s ``trim``), which must recompute and redraw that step alone. Quick mode
runs a part of the scene (Tg, mastering, Prony, Yeoh, hysteresis on the multi-indenter, Wilhelmy
and the files they read), so that every suite's quick mode together stays under two minutes.

The cached rerun is also timed as a separate ``labfric run`` process, imports included: that is
what a user waits for.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

from labfric.bench import Table

CACHED_RERUN_TARGET_S = 3.0
QUICK_STEPS = ["glass_transition", "hyperelastic", "hysteresis", "wilhelmy"]  # + mastering, prony
REPORT_WRITING_TARGET_S = 5.0


def _run(reg, scene: Path, out: Path, only):
    from labfric.runner import run_scene

    outcome = run_scene(reg, scene, out=str(out), only=only, progress=False)
    t, r = outcome.timing, outcome.report_stats
    return outcome, [len(outcome.executed), len(outcome.cached), t["steps_s"], r.get("report_html_s", 0.0),
                     r.get("report_html_cpu_s", 0.0), r.get("sections_rendered", 0),
                     r.get("sections_drawn_early", 0), r.get("early_cpu_s", 0.0), r.get("sections_from_cache", 0),
                     r.get("workbook_s", 0.0), t["report_s"], t["total_s"]]


def run(quick: bool = False) -> list[Table]:
    from labfric.registry import build_registry
    from labfric.sample import sample_dir

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
    table = Table(f"Report of the demo scene{' (quick: Tg, mastering, Prony, Yeoh, hysteresis, Wilhelmy)' if quick else ''}: "
                  "first run, cached rerun, one change",
                  ["run", "computed", "from_store", "steps_s", "report_html_s", "report_html_cpu_s", "sections_drawn",
                   "drawn_early", "early_cpu_s", "sections_cached", "workbook_s", "writing_s", "total_s"])
    with tempfile.TemporaryDirectory(prefix="labfric-bench-report-") as tmp:
        data = Path(tmp) / "sample_data"
        shutil.copytree(sample_dir(), data, ignore=shutil.ignore_patterns("__pycache__", "*.py"))
        scene = data / "scene.toml"
        out = Path(tmp) / "out"
        only = QUICK_STEPS if quick else None
        _, first = _run(reg, scene, out, only)
        table.add("first run", *first)
        _, cached = _run(reg, scene, out, only)
        table.add("cached rerun", *cached)
        text = scene.read_text(encoding="utf-8")
        scene.write_text(text.replace('[steps.wilhelmy]\ninputs = ["dcat"]',
                                      '[steps.wilhelmy]\ninputs = ["dcat"]\nparams = { trim = 0.16 }'),
                         encoding="utf-8")
        changed_outcome, changed = _run(reg, scene, out, only)
        table.add("one change (wilhelmy trim)", *changed)
        scene.write_text(text, encoding="utf-8")
        args = [sys.executable, "-m", "labfric.cli", "run", str(scene), "--out", str(out)]
        if only:
            args += ["--only", *only]
        _run(reg, scene, out, only)  # back to the unchanged scene, every section cached
        import resource

        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run(args, capture_output=True, text=True)
        process_s = time.perf_counter() - t0
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        process_cpu_s = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    html_first, html_first_cpu = first[3], first[4]
    from labfric.report.page import report_workers

    workers = max(1, min(report_workers(), first[5]))
    table.notes.append("report_html_s: writing report.html (report_html_cpu_s: the CPU time of this process and its "
                       f"{workers} drawing worker(s)); writing_s: report.html and results.xlsx together; "
                       "total_s: the run in this process (plan, steps, writing; imports excluded)")
    table.notes.append(f"cached rerun as its own 'labfric run' process, imports included: {process_s:.2f} s wall, "
                       f"{process_cpu_s:.2f} s CPU"
                       + ("" if proc.returncode == 0 else f" (exit code {proc.returncode})"))
    table.notes.append("timings on a shared machine vary by a factor of two; the cached/first ratio is steadier: "
                       f"{cached[-1] / first[-1]:.3f}")
    table.notes.append("sections_drawn: report sections rendered with their figures; sections_cached: taken "
                       "from the fragment cache by the step's key")
    table.notes.append("drawn_early: of sections_drawn, those drawn while the steps still computed, by an "
                       "idle-priority process on the cores the steps left free (labfric.report.early); early_cpu_s: "
                       "its CPU time, which is not in report_html_cpu_s; on a machine busy with other work it "
                       "draws little or nothing (it takes no core another process wants)")
    # judged on CPU time: on the shared machine the wall time mostly measures the neighbours
    # (both are printed); on a quiet machine the two agree
    table.target(f"cached rerun under {CACHED_RERUN_TARGET_S:g} s (own process, CPU time)",
                 process_cpu_s < CACHED_RERUN_TARGET_S, f"{process_cpu_s:.2f} s CPU, {process_s:.2f} s wall")
    # judged on the wall time a user waits; on a busy machine that measures the neighbours too, so
    # the load average is printed beside it (the CPU time of the process and its workers as well)
    import os

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    what = (f"the quick part of the demo ({first[5]} sections; the whole demo is judged without --quick)" if quick
            else f"the whole demo ({first[5]} sections)")
    table.target(f"first run's report.html under {REPORT_WRITING_TARGET_S:g} s, {what} (wall time; meant for a "
                 "quiet machine)", html_first < REPORT_WRITING_TARGET_S,
                 f"{html_first:.1f} s wall at load average {load:.1f} on {os.cpu_count()} cores; "
                 f"{html_first_cpu:.1f} s CPU over this process and {workers} worker(s), "
                 f"{first[6]} section(s) drawn while the steps ran ({first[7]:.1f} s CPU)")
    table.target("one change draws only the changed step's sections",
                 changed_outcome.executed == ["wilhelmy"] and changed[5] == 1,
                 f"computed {', '.join(changed_outcome.executed) or 'nothing'}, {changed[5]} section(s) drawn")
    return [table]
