"""Report sections drawn while a run's steps still compute.

A step's report section depends only on that step's result (an input's only on its measurements)
and on the code that draws it, which its fragment key covers (``labfric.report.page``); a result
is final once its step has ended (the summary, which reads every step, is not a drawn section: it
is written with the page). So the sections of finished steps can be drawn while later steps
compute: a run's steps leave cores idle (most steps are short and wait on the few long ones, whose
tails run alone), and a first report would otherwise draw every figure after the last step.

``EarlyDrawing`` is the run's ``when_idle`` hook (``labfric.run.execute.execute_plans``): called in
the run's main thread while a worker of the step pool is free. It forks one drawing process at a
time for the sections of the steps finished so far that the fragment cache does not hold; that
process inherits the results, the registry and the warm matplotlib (no pickling on the way in) and
sends each section's HTML back as it is drawn. It runs under Linux's ``SCHED_IDLE`` policy: it is
given a core only when no other process of the machine wants one, so it cannot take CPU from a
step (or from a neighbour's work on a shared machine; there it simply draws less). The same process
makes each finished step's workbook sheet (``labfric.report.workbook.sheets_of_result``, keyed
by the step's key and its place among the results). When the last step ends, ``finish`` keeps
what was sent and ends the process; the page draws the rest as before
(``labfric.report.page.draw_sections``) and the workbook makes the sheets it was not given. The same code draws the same bytes in any process
(the shared caches and the drawing shortcuts are byte-for-byte, ``tests/report``), so the page is
the one that drawing everything at the end gives (tested).

Measured (``labfric bench report``, the demo's first run, load 0.2-0.7 on 2 cores, 2026-12-24):
steps 6.8 s, report.html 3.8 s (7.4 s CPU over the process and its 2 workers), 2 of the 72
sections drawn while the steps ran (0.65 s CPU): on the demo the idle core time is mostly the
granite step's tail (about 2 s quiet), and the report's warm-up (matplotlib and the log tick
labels, 1.2 s CPU, ``labfric.report.page.warm_report_drawing``) takes it first, as it should (it
would otherwise sit in front of the drawing workers); what is drawn early grows with the idle
time a scene leaves. Under load (other work on both cores) nothing is drawn early, by design.

Where it does not apply: not Linux (the drawing workers fork only there), one report worker
(``LABFRIC_REPORT_WORKERS=1``) or a serial run (no idle worker: the hook is never called).
"""

from __future__ import annotations

import os
import sys
from typing import Any

from labfric.report.cache import FragmentCache


def _children_cpu_s() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _idle_priority() -> None:
    """This process only on a core nothing else wants (Linux SCHED_IDLE); else the lowest nice."""
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    except (AttributeError, OSError):
        try:
            os.nice(19)
        except OSError:
            pass


def _draw_early(reg, jobs: list[tuple[str, Any, str, tuple | None]], conn) -> None:
    """The drawing process: each job's sections sent as (key, sections, sheet place, sheets) once
    drawn (a step's workbook sheets made too, ``labfric.report.workbook.sheets_of_result``)."""
    from labfric.report.page import _draw_collecting, _quiet_worker
    from labfric.report.workbook import sheets_of_result

    _idle_priority()
    _quiet_worker()  # silent, ends with the run, its collector off
    for kind, obj, key, place in jobs:
        items = _draw_collecting((reg, kind, obj))
        sheets = None
        if place is not None:
            try:
                sheets = sheets_of_result(place[1], obj.name, obj.result)
            except Exception:  # the workbook makes it again, and says what is wrong
                sheets = None
        conn.send((key, items, place, sheets))
    conn.close()


def _read_all(receive, inbox: list) -> None:
    """Every message of a drawing process into ``inbox``, until its end of the pipe closes."""
    try:
        while True:
            inbox.append(receive.recv())
    except (EOFError, OSError):  # its end, or a message cut off by it
        pass
    finally:
        receive.close()


class EarlyDrawing:
    """The sections of a run's finished steps drawn on idle cores while its other steps compute
    (the module's docstring); ``finish()`` returns them by fragment key for ``build_report_html``."""

    def __init__(self, reg, scene, outcome):
        from labfric.report.page import report_workers

        self.reg, self.scene, self.outcome = reg, scene, outcome
        self.drawn: dict[str, list[dict]] = {}
        #: workbook sheets of finished steps by (step key, place among the results, step name)
        self.sheets: dict[tuple[str, int, str], list] = {}
        self.cpu_s = 0.0            # CPU of the drawing processes (they run on idle cores only)
        self.processes = 0
        self._given: set[str] = set()   # keys handed to a drawing process (drawn or being drawn)
        self._drawer = None             # (process, reader thread, inbox) of the one drawing now
        self._finished_seen = -1
        self._warming = None            # the thread warming matplotlib, while one part runs
        self._cache = None
        self.enabled = sys.platform.startswith("linux") and report_workers() > 1

    def __call__(self) -> None:
        """The ``when_idle`` hook: warm matplotlib (a part per idle moment, in a thread), take what
        was drawn, give the drawing process the sections of newly finished steps when it is free."""
        if not self.enabled:
            return
        if not self._warm():
            return
        self._receive()
        finished = len(self.outcome.status)
        if self._drawer is not None or finished == self._finished_seen:
            return
        self._finished_seen = finished
        jobs = self._new_jobs()
        if jobs:
            self._start(jobs)

    def _warm(self) -> bool:
        """True once matplotlib is warm in this process (what every drawing process, early or at
        the end, inherits); else its next part is begun in a thread of its own, one part per idle
        moment. Not in this (the main) thread: held there for 0.8 s (the imports), it collected no
        finished step meanwhile, and the steps waiting for one started that much later (measured
        on the demo: prony's dependents, on the way to the granite step). No process is forked
        while a part runs (a fork while a thread imports could give the child a held import lock)."""
        from labfric.report.page import report_drawing_warm, warm_report_drawing_part

        if self._warming is not None:
            if self._warming.is_alive():
                return False
            self._warming.join()
            self._warming = None
        if report_drawing_warm():
            return True
        if not self.enabled:
            return False
        import threading

        def part() -> None:
            try:
                warm_report_drawing_part()
            except Exception:  # the report warms or fails on its own later; nothing early then
                self.enabled = False

        self._warming = threading.Thread(target=part, name="labfric-report-warm-up", daemon=True)
        self._warming.start()
        return False

    def _new_jobs(self) -> list[tuple[str, Any, str, tuple | None]]:
        from labfric.report.page import planned_sections
        from labfric.report.view import view_of_outcome

        view = view_of_outcome(self.scene, self.outcome)
        if self._cache is None:
            self._cache = FragmentCache(view.cache_dir)
        places = self._sheet_places(view)
        jobs = []
        for kind, obj, key in planned_sections(view, self.reg):
            if not key or key in self._given:
                continue
            self._given.add(key)
            if self._cache.holds(key):
                continue  # the page takes it from the cache (and the workbook its sheets)
            jobs.append((kind, obj, key, places.get(obj.name) if kind == "step" and obj.key else None))
        return jobs

    def _sheet_places(self, view) -> dict[str, tuple[str, int, str]]:
        """Each analysis step's place among the workbook's results as it will be if the steps
        still to come all give results (one that fails moves the places after it: those sheets are
        then made again by the workbook, as a place is part of their key)."""
        failed = {name for name, status in self.outcome.status.items() if status in ("failed", "skipped")}
        places, n = {}, 0
        for step in view.steps:
            if step.is_read or step.name in failed:
                continue
            n += 1
            places[step.name] = (step.key, n, step.name)
        return places

    def _start(self, jobs: list[tuple[str, Any, str]]) -> None:
        import gc
        import multiprocessing as mp

        context = mp.get_context("fork")
        receive, send = context.Pipe(duplex=False)
        process = context.Process(target=_draw_early, args=(self.reg, jobs, send), daemon=True,
                                  name="labfric-early-drawing")
        gc.freeze()  # what it inherits is neither scanned nor copied by its collections
        try:
            process.start()
        except OSError:
            receive.close()
            self.enabled = False
            return
        finally:
            gc.unfreeze()
            send.close()  # the child holds the sending end: its end is this end's EOF
        self.processes += 1
        # read by a thread of its own: a section larger than the pipe's buffer arrives in pieces,
        # as the idle-priority process gets a core; this thread must never wait on that (it
        # collects the finished steps). No process is forked while a reader runs (it ends with
        # its drawing process's end of the pipe).
        import threading

        inbox: list = []
        reader = threading.Thread(target=_read_all, args=(receive, inbox), daemon=True,
                                  name="labfric-early-drawing-reader")
        reader.start()
        self._drawer = (process, reader, inbox)

    def _receive(self, until_end: bool = False) -> None:
        """Keep the sections received so far (all of them until the process ends, with ``until_end``)."""
        if self._drawer is None:
            return
        process, reader, inbox = self._drawer
        if until_end:
            reader.join()
        ended = not reader.is_alive()
        while inbox:
            key, items, place, sheets = inbox.pop(0)
            self.drawn[key] = items
            if place is not None and sheets is not None:
                self.sheets[place] = sheets
        if ended:  # its end of the pipe closed (a section cut off by its end is drawn by the page)
            cpu0 = _children_cpu_s()
            process.join()
            self.cpu_s += _children_cpu_s() - cpu0
            self._drawer = None

    def finish(self) -> dict[str, list[dict]]:
        """The last step has ended: keep what was drawn, end the drawing process (the section it is
        drawing is drawn with the rest), and return the sections by fragment key."""
        if self._warming is not None:  # the part under way ends before the report's workers fork
            self._warming.join()
            self._warming = None
        self._receive()
        if self._drawer is not None:  # still drawing (it may have ended since the last look)
            self._drawer[0].kill()
            self._receive(until_end=True)
        return self.drawn

    def stats(self) -> dict[str, float]:
        return {"early_processes": self.processes, "early_cpu_s": self.cpu_s}
