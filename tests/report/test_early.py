"""Report sections drawn while a run's steps compute (``labfric.report.early``): the same bytes as
drawing every section at the end, on an idle-priority process, and a drawing cut off by the last
step's end loses nothing."""

from __future__ import annotations

import os
import re
import shutil
import sys

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="the report forks its drawing processes on Linux only")

SCENE = """
[scene]
name = "early drawing"
[[inputs]]
id = "tsweep"
file = "ares_trios_text_sweeps.txt"
[steps.glass_transition]
inputs = ["tsweep"]
[steps.tg_wide]
analysis = "glass_transition"
inputs = ["tsweep"]
params = { window = 5 }
[outputs]
results = ["glass_transition", "tg_wide"]
"""


@pytest.fixture
def finished_run(tmp_path, samples, registry):
    """A scene whose steps are computed (in this process) and not yet reported: its scene and outcome."""
    from labfric.run.execute import execute_plans
    from labfric.run.outcome import Outcome
    from labfric.run.plan import plan_scene
    from labfric.run.scene import read_scene_toml, scene_from_toml
    from labfric.run.store import ResultStore

    shutil.copyfile(samples / "ares_trios_text_sweeps.txt", tmp_path / "ares_trios_text_sweeps.txt")
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    scene = scene_from_toml(read_scene_toml(path), path)
    plan = plan_scene(registry, scene, None)
    outcome = Outcome(plan=plan, store_path=None)  # no store folder: no fragment cache either
    store = ResultStore(tmp_path / "store.sqlite")
    try:
        execute_plans(registry, store, [(plan, scene, outcome)], jobs=1)
    finally:
        store.close()
    from labfric.report.page import warm_report_drawing

    warm_report_drawing()  # as a run's first idle moments do, part by part: the hook's next call forks
    return scene, outcome


def _page_without_time(html: str) -> str:
    return re.sub(r"<p>labfric [^<]*</p>", "", html)


@pytest.fixture
def normal_priority(monkeypatch):
    """The drawing process at normal priority: on a busy test machine an idle-priority process may
    wait long for a core, and what is tested here is what it draws."""
    import labfric.report.early as early

    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "2")
    monkeypatch.setattr(early, "_idle_priority", lambda: None)


def test_sections_drawn_early_are_the_bytes_drawn_at_the_end(finished_run, registry, normal_priority):
    """The truth is the page as it was written before sections were drawn early: every section drawn
    after the last step by the page's own drawing workers (``draw_sections``)."""
    from labfric.report.early import EarlyDrawing
    from labfric.report.page import build_report_html, planned_sections
    from labfric.report.view import view_of_outcome

    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    early()  # the run's hook: forks the drawing process for every finished step and input
    early._receive(until_end=True)  # let it finish (a run would end it at its last step)
    view = view_of_outcome(scene, outcome)
    keys = [key for _, _, key in planned_sections(view, registry)]
    assert len(keys) == 3 and set(early.drawn) == set(keys)  # two steps, one input
    assert early.processes == 1 and early.cpu_s > 0
    at_end = build_report_html(view_of_outcome(scene, outcome), reg=registry)
    with_early = view_of_outcome(scene, outcome)
    pipelined = build_report_html(with_early, reg=registry, drawn=early.drawn)
    assert with_early.stats["sections_drawn_early"] == 3 and with_early.stats["sections_rendered"] == 3
    assert _page_without_time(pipelined) == _page_without_time(at_end)
    assert "<svg" in pipelined


def test_workbook_sheets_made_early_are_those_the_workbook_makes(finished_run, registry, normal_priority, tmp_path):
    """Each finished step's sheet, made by the drawing process under (step key, place, name), is the
    sheet the workbook makes for that step at the end, at the same place; given them, the workbook
    is the same file content."""
    import zipfile

    from labfric.report.early import EarlyDrawing
    from labfric.report.files import summaries_of
    from labfric.report.view import view_of_outcome
    from labfric.report.workbook import sheets_of_result, write_workbook

    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    early()
    early._receive(until_end=True)
    view = view_of_outcome(scene, outcome)
    at_end = {(view.steps[[s.name for s in view.steps].index(name)].key, n, name): sheets_of_result(n, name, result)
              for n, (name, result) in enumerate(view.results.items(), start=1)}
    assert len(at_end) == 2 and {k: [tuple(x) for x in v] for k, v in early.sheets.items()} == at_end

    def sheets_in(path):
        with zipfile.ZipFile(path) as book:
            return {n: book.read(n) for n in book.namelist()}

    write_workbook(tmp_path / "given.xlsx", view, summaries_of(view, registry), prepared=early.sheets)
    write_workbook(tmp_path / "made.xlsx", view, summaries_of(view, registry))
    assert sheets_in(tmp_path / "given.xlsx") == sheets_in(tmp_path / "made.xlsx")


def test_a_drawing_cut_off_by_the_last_step_loses_no_section(finished_run, registry, normal_priority):
    """``finish`` as soon as the drawing process started: whatever it sent is kept, the section it was
    drawing (cut off mid-message, perhaps) is drawn with the rest; the page is the whole page."""
    from labfric.report.early import EarlyDrawing
    from labfric.report.page import build_report_html
    from labfric.report.view import view_of_outcome

    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    early()
    drawn = early.finish()
    assert early._drawer is None and len(drawn) < 3
    view = view_of_outcome(scene, outcome)
    page = build_report_html(view, reg=registry, drawn=drawn)
    assert view.stats["sections_rendered"] == 3 and view.stats["sections_drawn_early"] == len(drawn)
    assert page.count("<details class='sec'") == 3


def test_finish_after_the_drawing_process_ended_by_itself(finished_run, registry, normal_priority):
    """The drawing process drew everything and ended before the last step did: finish keeps it all."""
    from labfric.report.early import EarlyDrawing

    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    early()
    process, reader, _ = early._drawer
    reader.join(timeout=60)  # everything it sent was read, and its end of the pipe closed
    process.join(timeout=60)
    assert process.exitcode == 0 and early._drawer is not None  # not looked at since it ended
    assert len(early.finish()) == 3 and early._drawer is None


def test_the_drawing_process_runs_only_on_idle_cores(finished_run, registry, monkeypatch):
    """It runs under SCHED_IDLE (no core taken from a step or a neighbour), not in this process, its
    collector off as the page's drawing workers'."""
    import gc

    import labfric.report.page as page
    from labfric.report.early import EarlyDrawing

    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "2")
    monkeypatch.setattr(page, "_draw_one", lambda job: [{"title": "t", "order": 0, "html": repr(
        (os.getpid(), os.sched_getscheduler(0), gc.isenabled()))}])
    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    early()
    early._receive(until_end=True)
    seen = {items[0]["html"] for items in early.drawn.values()}
    assert len(early.drawn) == 3 and len(seen) == 1
    pid, policy, collecting = eval(seen.pop())
    assert pid != os.getpid() and policy == os.SCHED_IDLE and collecting is False


def test_the_warm_up_comes_in_parts_one_per_idle_moment(monkeypatch):
    """Each part holds the run's main thread a short while (no step is collected meanwhile): the
    first imports matplotlib, each next parses the tick labels of one log axis (four), then done."""
    import labfric.report.page as page

    page.warm_matplotlib()
    monkeypatch.setattr(page, "_LABELS_WARM", [])  # as before a run's first idle moment, matplotlib warm
    parts = [page.warm_report_drawing_part() for _ in range(5)]
    assert parts == [False, False, False, True, True] and len(page._LABELS_WARM) == 4


def test_the_warm_up_runs_beside_the_run_s_main_thread(finished_run, registry, normal_priority, monkeypatch):
    """An idle moment begins a part of the warm-up in a thread and returns at once (the run's main
    thread goes on collecting finished steps); nothing is forked while a part runs; once warm, the
    next idle moment forks the drawing process."""
    import threading
    import time

    import labfric.report.page as page
    from labfric.report.early import EarlyDrawing

    parts, warm = [], []

    def part():
        time.sleep(0.3)
        parts.append(threading.current_thread().name)
        warm.append(True)
        return True

    monkeypatch.setattr(page, "report_drawing_warm", lambda: bool(warm))
    monkeypatch.setattr(page, "warm_report_drawing_part", part)
    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    t0 = time.perf_counter()
    early()
    assert time.perf_counter() - t0 < 0.2 and early._warming is not None and early.processes == 0
    early()  # the part still runs: nothing forked
    assert early.processes == 0
    early._warming.join()
    early()
    assert parts == ["labfric-report-warm-up"] and early.processes == 1
    early.finish()


def test_nothing_drawn_early_with_one_report_worker(finished_run, registry, monkeypatch):
    """``LABFRIC_REPORT_WORKERS=1`` draws the report in the labfric process: no drawing process."""
    from labfric.report.early import EarlyDrawing

    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "1")
    scene, outcome = finished_run
    early = EarlyDrawing(registry, scene, outcome)
    early()
    assert early.finish() == {} and early.processes == 0


def test_the_timing_line_counts_sections_drawn_while_the_steps_ran():
    from types import SimpleNamespace

    from labfric.run.runner import timing_line

    outcome = SimpleNamespace(timing={"total_s": 10.0, "setup_s": 0.2, "steps_s": 7.0, "report_s": 2.0,
                                      "report_cpu_s": 2.5},
                              report_stats={"report_html_s": 1.0, "sections_rendered": 72, "sections_from_cache": 0,
                                            "sections_drawn_early": 60, "early_cpu_s": 5.25, "workbook_s": 1.0},
                              executed=["a"] * 51, cached=[])
    assert "html 1.0 s (72 sections drawn, 60 of them while the steps ran (CPU 5.2 s), 0 from cache)" \
        in timing_line(outcome)
    outcome.report_stats["sections_drawn_early"] = 0
    assert "html 1.0 s (72 sections drawn, 0 from cache)" in timing_line(outcome)
