"""Running analyses: one at a time from the command line, or a whole scene.

A scene runs like pytest fixtures: each analysis names what it needs, the planner takes the closure
of what the requested outputs need (adding a needed analysis the scene does not configure, with its
defaults), orders it, and gives every step a content key (see ``store.py``). Steps whose key is in
the results store are taken from it; the others are computed and stored. A step that fails is
reported and skips only the steps that depend on it.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from labfric import __version__
from labfric.analysis import Analysis, Inputs, Result
from labfric.errors import InputError, LabfricError, UsageError
from labfric.measurement import jsonable, sha256_path


# --- one analysis from the command line ----------------------------------------------------------

def analyze_files(reg, name: str, paths: list[str], params: dict[str, str], reader: str | None = None,
                  options: dict[str, str] | None = None, out: str | None = None) -> tuple[Result, Analysis]:
    analysis: Analysis = reg.analysis(name)
    measurements, results, tables = [], {}, {}
    for p in paths:
        path = Path(p)
        if path.suffix.lower() == ".json" and path.is_file():
            results.update(_load_result_json(path))
            continue
        try:
            found = reg.read(path, reader=reader, options=options)
        except InputError as exc:
            if path.suffix.lower() == ".csv" and path.is_file() and "not a recognised" in exc.message:
                tables[path.stem] = _load_plain_csv(path)
                continue
            raise
        wrong = [m.kind for m in found if not analysis.accepts(m.kind)]
        if wrong and len(wrong) == len(found):
            raise InputError(f"holds {', '.join(sorted(set(wrong)))}; analysis {name} takes "
                             f"{', '.join(analysis.inputs) or 'no measurements'}", path)
        measurements += [m for m in found if analysis.accepts(m.kind)]
    missing = [r for r in analysis.needs if r not in results]
    if missing:
        raise UsageError(f"analysis {name} needs the result of {', '.join(missing)}: pass its JSON "
                         f"(labfric analyze {missing[0]} ... --json > {missing[0]}.json)")
    if analysis.min_inputs and len(measurements) < analysis.min_inputs and not tables and not results:
        raise UsageError(f"analysis {name} needs at least {analysis.min_inputs} measurement(s) of "
                         f"{', '.join(analysis.inputs)}")
    resolved = analysis.resolve_parameters(params)
    t0 = time.perf_counter()
    result = _call(analysis, Inputs(measurements=measurements, results=results, tables=tables), resolved)
    result.info = _info(analysis, resolved, measurements, time.perf_counter() - t0)
    if out:
        from labfric.report import write_analysis_outputs

        from labfric.fsutil import refuse_inputs

        out_dir = Path(out)
        refuse_inputs([out_dir / "result.json"], paths)
        write_analysis_outputs(out_dir, analysis, result)
    return result, analysis


def _load_result_json(path: Path) -> dict[str, Result]:
    try:
        obj = json.loads(path.read_text(encoding="utf-8-sig"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"not a labfric result JSON ({exc})", path) from None
    if isinstance(obj, dict) and "results" in obj and "executed_steps" in obj:
        # a scene's results.json: every step's result, under the result name it provides
        out = {}
        for step, res in obj["results"].items():
            r = Result.from_json(res)
            out[r.info.get("provides", step)] = r
        return out
    if not isinstance(obj, dict):
        raise InputError("not a labfric result JSON (expected an object)", path)
    r = Result.from_json(obj)
    return {r.info.get("provides") or r.info.get("analysis") or path.stem: r}


def _load_plain_csv(path: Path):
    import pandas as pd

    try:
        return pd.read_csv(path)
    except Exception as exc:
        raise InputError(f"not a readable CSV table ({type(exc).__name__}: {exc})", path) from None


def _call(analysis: Analysis, inputs: Inputs, params: dict[str, Any]) -> Result:
    from labfric.executor import call_analysis

    return call_analysis(analysis, inputs, params)


def _info(analysis: Analysis, params: dict[str, Any], measurements: list, seconds: float) -> dict[str, Any]:
    return {"analysis": analysis.name, "provides": analysis.provides, "version": analysis.version,
            "labfric_version": __version__, "parameters": jsonable(params),
            "inputs": [m.provenance.to_dict() for m in measurements if m.provenance],
            "wall_time_s": round(seconds, 6)}


# --- scenes --------------------------------------------------------------------------------------

@dataclass
class ReadStep:
    name: str  # 'read:<input id>'
    input_id: str
    path: Path
    reader: str
    reader_version: str
    options: dict[str, str]
    key: str = ""
    error: str | None = None  # the file is missing or no reader recognises it
    condition: str | None = None  # the scene input's lubricant, stamped on its measurements


@dataclass
class AnalysisStep:
    name: str
    analysis: Analysis
    params: dict[str, Any]
    reads: list[str]  # read step names
    upstream: dict[str, str]  # result name -> step name
    implicit: bool = False
    key: str = ""  # the exact key (see resolve_key); before the run, the key over every upstream result
    base_key: str = ""  # everything but the upstream results' keys


@dataclass
class Plan:
    steps: list  # ReadStep | AnalysisStep, in execution order
    requested: list[str]

    def by_name(self, name: str):
        return next(s for s in self.steps if s.name == name)


@dataclass
class Outcome:
    plan: Plan
    store_path: Path | None = None
    executed: list[str] = field(default_factory=list)
    cached: list[str] = field(default_factory=list)
    executed_reads: list[str] = field(default_factory=list)
    cached_reads: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    results: dict[str, Result] = field(default_factory=dict)
    measurements: dict[str, list] = field(default_factory=dict)
    results_json: dict[str, Any] = field(default_factory=dict)
    written: list[Path] = field(default_factory=list)
    status: dict[str, str] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    report_stats: dict[str, Any] = field(default_factory=dict)
    timing: dict[str, float] = field(default_factory=dict)

    @property
    def plan_errors(self) -> dict[str, str]:
        """Read steps that cannot run: a missing input file, no reader for it, an unknown reader."""
        return {s.name: s.error for s in self.plan.steps if isinstance(s, ReadStep) and s.error}

    def plan_text(self) -> str:
        lines = []
        for i, s in enumerate(self.plan.steps, start=1):
            state = self.status.get(s.name, "")
            if isinstance(s, ReadStep):
                if s.error:
                    state = f"error: {s.error}"
                lines.append(f"{i:>2}. {s.name:<28} reader {s.reader} {s.reader_version}: {s.path}  [{state}]")
            else:
                deps = ", ".join(s.reads + [f"{r}<-{st}" for r, st in s.upstream.items()]) or "-"
                extra = " (needed, scene defaults)" if s.implicit else ""
                lines.append(f"{i:>2}. {s.name:<28} {s.analysis.name} v{s.analysis.version}{extra} from {deps}  [{state}]")
        return "\n".join(lines) if lines else "nothing to do"


def plan_scene(reg, scene, only: list[str] | None = None) -> Plan:
    from labfric.scene import SceneStep
    from labfric.store import make_key

    steps: dict[str, SceneStep] = dict(scene.steps)
    # analyses by step; a step names an analysis that must exist
    analyses: dict[str, Analysis] = {}
    for name, s in steps.items():
        try:
            analyses[name] = reg.analysis(s.analysis)
        except UsageError as exc:
            raise InputError(f"[steps.{name}]: {exc}", scene.path) from None

    known_results = sorted({e.obj.provides for e in reg.analyses.values()})
    for name, s in steps.items():
        analysis = analyses[name]
        takes = list(analysis.needs) + list(analysis.uses)
        for slot, target in s.results.items():
            if slot not in takes:
                what = "not a result any analysis provides" if slot not in known_results else \
                    f"a result analysis {analysis.name} does not use"
                raise InputError(f"[steps.{name}] results: {slot!r} is {what}; {analysis.name} takes "
                                 f"{', '.join(takes) or 'no results'}", scene.path)
            if target in steps and analyses[target].provides != slot:
                raise InputError(f"[steps.{name}] results: {slot} = {target!r}, but step {target!r} provides "
                                 f"{analyses[target].provides!r}, not {slot!r}", scene.path)

    def provider(step: SceneStep, result_name: str, required: bool) -> str | None:
        if result_name in step.results:
            target = step.results[result_name]
            if target not in steps:
                raise InputError(f"[steps.{step.name}] results: no step named {target!r} (steps: "
                                 f"{', '.join(steps)})", scene.path)
            return target
        found = [n for n, a in analyses.items() if a.provides == result_name and n != step.name]
        if len(found) > 1:
            raise InputError(f"several steps provide {result_name!r} ({', '.join(found)}); say which one in "
                             f"[steps.{step.name}] results = {{ {result_name} = \"...\" }}", scene.path)
        if found:
            return found[0]
        if not required:
            return None
        # a needed analysis the scene does not configure: run it with its defaults
        try:
            analysis = next(e.obj for e in reg.analyses.values() if e.obj.provides == result_name)
        except StopIteration:
            raise InputError(f"[steps.{step.name}] needs the result {result_name!r}, which no analysis "
                             "provides", scene.path) from None
        steps[result_name] = SceneStep(name=result_name, analysis=analysis.name, implicit=True)
        analyses[result_name] = analysis
        return result_name

    if only:
        requested = list(only)
    elif scene.outputs is not None:
        requested = list(scene.outputs)
    else:
        requested = list(steps)
    for r in requested:
        if r not in steps:
            alt = [n for n, a in analyses.items() if a.provides == r]
            if len(alt) == 1:
                requested[requested.index(r)] = alt[0]
            else:
                raise InputError(f"no step named {r!r} (steps: {', '.join(steps) or 'none'})", scene.path)

    # closure in dependency order (depth first, cycles are an error)
    order: list[str] = []
    upstream: dict[str, dict[str, str]] = {}
    visiting: set[str] = set()

    def visit(name: str) -> None:
        if name in order:
            return
        if name in visiting:
            raise InputError(f"steps depend on each other in a cycle through {name!r}", scene.path)
        visiting.add(name)
        step, analysis = steps[name], analyses[name]
        ups: dict[str, str] = {}
        for r in analysis.needs:
            ups[r] = provider(step, r, required=True)
        for r in analysis.uses:
            p = provider(step, r, required=False)
            if p is not None:
                ups[r] = p
        for r in analysis.collects:
            for n in [n for n, a in analyses.items() if a.provides == r and n != name]:
                ups[f"{r}@{n}"] = n
        for p in ups.values():
            visit(p)
        upstream[name] = ups
        visiting.discard(name)
        order.append(name)

    for r in requested:
        visit(r)

    # read steps for the inputs the closure consumes
    reads: dict[str, ReadStep] = {}
    kinds_cache: dict[str, tuple[str, ...]] = {}

    def read_step(input_id: str) -> ReadStep:
        if input_id in reads:
            return reads[input_id]
        inp = scene.input(input_id)
        try:
            if not inp.file.exists():
                raise InputError("no such file", inp.file)
            reader = reg.reader(inp.reader) if inp.reader else reg.detect(inp.file)
        except LabfricError as exc:
            # a bad input fails its own read step and what depends on it, not the whole scene
            kinds_cache[input_id] = ()
            rs = ReadStep(name=f"read:{input_id}", input_id=input_id, path=inp.file, reader="?",
                          reader_version="?", options=dict(inp.options), error=str(exc))
            rs.key = make_key("unreadable", str(inp.file))
            reads[input_id] = rs
            return rs
        kinds_cache[input_id] = tuple(reader.kinds)
        rs = ReadStep(name=f"read:{input_id}", input_id=input_id, path=inp.file, reader=reader.name,
                      reader_version=str(reader.version), options=dict(inp.options), condition=inp.condition)
        try:
            deps = [sha256_path(d) for d in reader.dependencies(inp.file, **inp.options) if Path(d).exists()]
        except Exception:  # a reader's dependency lookup must not stop the plan
            deps = []
        labels = [{"condition": inp.condition}] if inp.condition else []  # unlabelled keys stay as they were
        rs.key = make_key("read", sha256_path(inp.file), rs.reader, rs.reader_version, rs.options, deps, *labels)
        reads[input_id] = rs
        return rs

    plan_steps: list = []
    if not only and scene.show_inputs == "all":
        # the report shows every input file, so reading each is part of the requested output
        for inp in scene.inputs:
            plan_steps.append(read_step(inp.id))
    analysis_steps: dict[str, AnalysisStep] = {}
    for name in order:
        step, analysis = steps[name], analyses[name]
        if step.inputs is not None:
            ids = list(step.inputs)
        elif analysis.inputs:
            ids = []
            for inp in scene.inputs:
                read_step(inp.id)  # detects the reader, whose kinds decide
                if any(analysis.accepts(k) for k in kinds_cache[inp.id]):
                    ids.append(inp.id)
        else:
            ids = []
        rsteps = [read_step(i) for i in ids]
        try:
            params = analysis.resolve_parameters(step.params, scene.context)
        except UsageError as exc:
            raise InputError(f"[steps.{name}]: {exc}", scene.path) from None
        # file parameters are relative to the scene file, and their content is part of the key
        file_hashes = {}
        for p in analysis.parameters:
            value = params.get(p.name)
            if p.type == "path" and isinstance(value, str) and value:
                candidate = Path(value) if Path(value).is_absolute() else scene.path.parent / value
                if candidate.exists():
                    params[p.name] = str(candidate)
                    file_hashes[p.name] = sha256_path(candidate)
        ast = AnalysisStep(name=name, analysis=analysis, params=params, reads=[r.name for r in rsteps],
                           upstream=upstream[name], implicit=step.implicit)
        # which upstream results are present is part of the base (an analysis may branch on it);
        # their keys join only for the results the analysis actually reads (see resolve_key)
        ast.base_key = make_key("analysis", analysis.name, analysis.version, params, file_hashes,
                                sorted(r.key for r in rsteps), sorted(ast.upstream),
                                _scene_context_key(analysis, scene))
        ast.key = exact_key(ast.base_key, {r: analysis_steps[s].key for r, s in ast.upstream.items()})
        analysis_steps[name] = ast
        for r in rsteps:
            if r not in plan_steps:
                plan_steps.append(r)
        plan_steps.append(ast)
    return Plan(steps=plan_steps, requested=requested)


def exact_key(base_key: str, upstream_keys: dict[str, str]) -> str:
    """A step's key: its base and the keys of the upstream results it reads."""
    from labfric.store import make_key

    return make_key("analysis-exact", base_key, dict(sorted(upstream_keys.items())))


def _deps_key(base_key: str) -> str:
    return "uses:" + base_key


def resolve_key(store, s: "AnalysisStep", keys: dict[str, str]) -> tuple[str, bool]:
    """(key, known): the exact key from the set of upstream results the step read when it last ran
    with this base key (known=True), else the key over every upstream result (known=False).
    ``keys``: step name -> the final key of each step resolved so far."""
    upstream = {r: keys.get(st, "") for r, st in s.upstream.items()}
    record = store.get_result(_deps_key(s.base_key)) if store is not None else None
    used = record.data.get("used") if record is not None else None
    if isinstance(used, list) and set(used) <= set(upstream):
        return exact_key(s.base_key, {r: upstream[r] for r in used}), True
    return exact_key(s.base_key, upstream), False


def _scene_context_key(analysis: Analysis, scene) -> Any:
    """An analysis that reads the scene's tables directly (``scene_keys``) depends on them too."""
    keys = analysis.scene_keys
    ctx = scene.context
    return {k: ctx.get(k) for k in keys}


class Progress:
    """Where a run is, on stderr. On a terminal: one line redrawn in place (the step and what it
    says of itself). Elsewhere (CI logs, batch jobs): one line per step finished, with its time,
    and each message a long step gives about itself."""

    def __init__(self, total: int, enabled: bool, stream=None):
        self.total, self.done = total, 0
        self.stream = stream or sys.stderr
        self.enabled = enabled and total >= 0
        self.tty = self.enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.label = ""

    def _draw(self, text: str) -> None:
        width = 24
        filled = int(width * self.done / self.total) if self.total else width
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} {text[:60]:<60}")
        self.stream.flush()

    def step(self, label: str) -> None:
        self.label = label
        if self.tty:
            self._draw(label)

    def say(self, message: str) -> None:
        """A message from inside a step ('speed 2 of 4'), or from the runner ('writing report')."""
        if not self.enabled:
            return
        text = f"{self.label}: {message}" if self.label else message
        if self.tty:
            self._draw(text)
        else:
            self.stream.write(f"labfric: {text}\n")
            self.stream.flush()

    def finished(self, name: str, status: str, seconds: float) -> None:
        self.done += 1
        if self.enabled and not self.tty:
            self.stream.write(f"labfric: [{self.done}/{self.total}] {name}: {status} ({seconds:.1f} s)\n")
            self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\r" + " " * 96 + "\r")
            self.stream.flush()


def check_output_dir(out_dir: Path, files: tuple[str, ...] = (), what: str = "--out") -> None:
    """UsageError before any computation if the outputs cannot be written: ``out_dir`` is a file
    or lies under one, cannot be created or written, or one of ``files`` in it is a folder."""
    import os
    import tempfile

    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError(f"{what} {out_dir}: is a file, not a folder")
    existing = out_dir
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if existing.exists() and not existing.is_dir():
        raise UsageError(f"{what} {out_dir}: {existing} is a file, so no folder can be made under it")
    for name in files:
        target = out_dir / name
        if target.is_dir():
            raise UsageError(f"{what} {out_dir}: {target} is a folder; it must be free for the output file {name}")
    # a real probe: permission bits say nothing for root or on a read-only filesystem
    try:
        fd, probe = tempfile.mkstemp(prefix=".labfric-probe.", dir=existing)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise UsageError(f"{what} {out_dir}: cannot write there ({exc.strerror or exc})") from None


def _check_outputs(out_dir: Path, store_file: Path, report: bool, store_given: bool, inputs: list) -> None:
    """Before any computation: the outputs can be written (``check_output_dir``; the store too when
    it is not inside ``out_dir``) and none of them is an input file."""
    from labfric.fsutil import refuse_inputs

    check_output_dir(out_dir, ("report.html", "results.xlsx", "results.json") if report else ("results.json",))
    if store_given:  # else the store is inside out_dir, checked above
        check_output_dir(store_file.parent, (store_file.name,), what="--store")
    refuse_inputs([out_dir / n for n in ("report.html", "results.xlsx", "results.json")] + [store_file], inputs)


def run_scene(reg, scene_path, out: str | None = None, only: list[str] | None = None, plan_only: bool = False,
              store_path: str | None = None, report: bool = True, progress: bool = True,
              jobs: int | None = None, scheduler: str | None = None):
    """Run a scene (a ``[sweep]`` scene runs every variant: ``run_sweep``). ``jobs``: processes for
    independent steps (default: the machine's cores; 1 = in this process); ``scheduler``: a Dask
    scheduler address (or 'local') instead of the local processes."""
    from labfric.scene import read_scene_toml, scene_from_toml
    from labfric.store import ResultStore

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
        _plan_status(store_file, [outcome])
        return outcome

    _check_outputs(out_dir, store_file, report, bool(store_path or scene.store),
                   [i.file for i in scene.inputs] + [scene.path])
    store = ResultStore(store_file)
    bar = Progress(len(plan.steps), progress)
    t_steps, cpu_steps = time.perf_counter(), time.process_time()
    try:
        (keys,) = execute_plans(reg, store, [(plan, scene, outcome)], jobs=jobs, scheduler=scheduler, bar=bar)
        outcome.timing["steps_s"] = time.perf_counter() - t_steps
        outcome.timing["steps_cpu_s"] = time.process_time() - cpu_steps  # this process only (not the workers)
        outcome.results_json = _results_json(scene, plan, outcome, keys)
        from labfric.report import write_scene_outputs

        t_report, cpu_report = time.perf_counter(), time.process_time()
        bar.step("")
        outcome.written = write_scene_outputs(out_dir, scene, outcome, reg, report=report, progress=bar.say)
        outcome.timing["report_s"] = time.perf_counter() - t_report
        # CPU time too: on a shared machine the wall time says more about the neighbours
        outcome.timing["report_cpu_s"] = time.process_time() - cpu_report
    finally:
        bar.close()
        store.close()
    outcome.timing["total_s"] = time.perf_counter() - t_start
    outcome.timing["setup_s"] = t_steps - t_start
    return outcome


def _plan_status(store_file: Path, outcomes: list[Outcome]) -> None:
    """What a run would do, step by step: the exact keys resolved against the store as a run would."""
    from labfric.store import ResultStore

    store = ResultStore(store_file) if store_file.is_file() else None
    try:
        for o in outcomes:
            keys: dict[str, str] = {}
            for s in o.plan.steps:
                keys[s.name] = s.key if isinstance(s, ReadStep) else resolve_key(store, s, keys)[0]
                if isinstance(s, ReadStep) and s.error:
                    o.status[s.name] = "error"
                elif store is not None and store.has(keys[s.name]):
                    o.status[s.name] = "cached"
                else:
                    o.status[s.name] = "to run"
    finally:
        if store is not None:
            store.close()


def timing_line(outcome: Outcome) -> str:
    """'steps 42.1 s (3 computed, 13 from the store); report 4.2 s: html 3.1 s (5 sections drawn,
    21 from cache), workbook 1.1 s'."""
    t, r = outcome.timing, outcome.report_stats
    line = (f"timing: total {t.get('total_s', 0):.1f} s; plan {t.get('setup_s', 0):.1f} s; "
            f"steps {t.get('steps_s', 0):.1f} s ({len(outcome.executed)} computed, {len(outcome.cached)} from the store)")
    if r:
        line += (f"; report {t.get('report_s', 0):.1f} s (CPU {t.get('report_cpu_s', 0):.1f} s): "
                 f"html {r.get('report_html_s', 0):.1f} s "
                 f"({r.get('sections_rendered', 0)} sections drawn, {r.get('sections_from_cache', 0)} from cache), "
                 f"workbook {r.get('workbook_s', 0):.1f} s{' (from cache)' if r.get('workbook_from_cache') else ''}")
    return line


# --- executing plans -----------------------------------------------------------------------------

def _deps(s) -> list[str]:
    return [] if isinstance(s, ReadStep) else s.reads + list(s.upstream.values())


def execute_plans(reg, store, runs: list[tuple[Plan, Any, Outcome]], jobs: int | None = None,
                  scheduler: str | None = None, bar: "Progress | None" = None) -> list[dict[str, str]]:
    """Compute the steps of one or several plans (the variants of a sweep) into their outcomes;
    returns each plan's final step keys. A step runs once the steps it depends on are done, under
    its exact key (``resolve_key``); the same key in several plans is computed once; independent
    steps run at the same time on the executor (``labfric.executor``)."""
    from labfric.executor import Answer, PluginSpec, make_executor, seed_registry

    spec = PluginSpec(dirs=tuple(str(d) for d in getattr(reg, "plugin_dirs", ())))
    seed_registry(spec, reg)  # this process and the children it forks use the registry as built
    executor = make_executor(jobs, scheduler)
    bar = bar or Progress(0, False)
    pending = [(i, s) for i, (plan, _, _) in enumerate(runs) for s in plan.steps]
    keys: list[dict[str, str]] = [{} for _ in runs]
    done: set[tuple[int, str]] = set()
    running: dict[str, tuple[Any, list[tuple[int, Any]]]] = {}

    def collect(key: str) -> None:
        """Record the finished computation of ``key`` in every plan waiting for it."""
        future, waiters = running.pop(key)
        try:
            answer = future.result()
        except Exception as exc:  # a worker process died (killed, out of memory) or was lost
            answer = Answer(False, error=f"the worker computing it was lost: {type(exc).__name__}: {exc}")
        for n, (i, s) in enumerate(waiters):
            _, scene, outcome = runs[i]
            _finish_step(store, s, scene, outcome, answer, keys[i], store_it=n == 0)
            keys[i][s.name] = s.key
            done.add((i, s.name))
            outcome.seconds[s.name] = answer.seconds
            bar.finished(s.name, outcome.status.get(s.name, ""), answer.seconds)

    try:
        while pending or running:
            progressed = True
            while progressed:
                progressed, waiting = False, []
                for i, s in pending:
                    if not all((i, d) in done for d in _deps(s)):
                        waiting.append((i, s))
                        continue
                    progressed = True
                    if not isinstance(s, ReadStep):
                        s.key, _ = resolve_key(store, s, keys[i])
                    if s.key in running:  # the same computation for another variant
                        running[s.key][1].append((i, s))
                        continue
                    _, scene, outcome = runs[i]
                    bar.step(s.name)
                    job = _begin_step(store, s, scene, outcome, spec)
                    if job is None:
                        keys[i][s.name] = s.key
                        done.add((i, s.name))
                        outcome.seconds[s.name] = 0.0
                        bar.finished(s.name, outcome.status.get(s.name, ""), 0.0)
                    else:
                        running[s.key] = (executor.submit(job, say=bar.say), [(i, s)])
                        if executor.workers == 1:
                            # computed already, in this process: store it before the next step
                            # starts, so that a run killed at any point keeps what it finished
                            collect(s.key)
                pending = waiting
            if not running:
                continue
            by_future = {id(future): key for key, (future, _) in running.items()}
            for future in executor.wait_any([future for future, _ in running.values()]):
                collect(by_future[id(future)])
    finally:
        executor.close()
    for plan, _, outcome in runs:
        _in_plan_order(plan, outcome)
    return keys


def _in_plan_order(plan: Plan, outcome: Outcome) -> None:
    """Steps finish in any order on several processes; what is reported follows the plan, so that
    two runs of one scene give the same results.json whatever finished first."""
    rank = {s.name: i for i, s in enumerate(plan.steps)}
    for attr in ("executed", "cached", "executed_reads", "cached_reads"):
        getattr(outcome, attr).sort(key=lambda name: rank.get(name, len(rank)))
    outcome.failed = dict(sorted(outcome.failed.items(), key=lambda kv: rank.get(kv[0], len(rank))))
    outcome.results = dict(sorted(outcome.results.items(), key=lambda kv: rank.get(kv[0], len(rank))))
    reads = {s.input_id: i for i, s in enumerate(plan.steps) if isinstance(s, ReadStep)}
    outcome.measurements = dict(sorted(outcome.measurements.items(), key=lambda kv: reads.get(kv[0], len(reads))))


def _label(measurements: list, condition: str | None) -> None:
    if condition:
        for m in measurements:
            m.metadata["condition"] = condition


def _step_context(s: AnalysisStep, scene) -> dict:
    """Who the result is (step, upstream steps) and its inputs' condition: set on fresh and cached
    results alike, so a renamed step or a reused result never carries stale names."""
    conditions = sorted({i.condition for i in scene.inputs if f"read:{i.id}" in s.reads and i.condition})
    return {"step": s.name, "upstream": dict(s.upstream),
            "condition": conditions[0] if len(conditions) == 1 else (conditions or None)}


def _begin_step(store, s, scene, outcome: Outcome, spec):
    """Record a step that needs no computation (failed read, blocked, stored) and return None, or
    return the ``Job`` that computes it."""
    from labfric.executor import Job

    if isinstance(s, ReadStep):
        if s.error:
            outcome.failed[s.name] = s.error
            outcome.status[s.name] = "failed"
            return None
        cached = store.get_measurements(s.key)
        if cached is not None:
            _label(cached, s.condition)
            outcome.measurements[s.input_id] = cached
            outcome.cached_reads.append(s.name)
            outcome.status[s.name] = "cached"
            return None
        return Job(kind="read", name=s.name, plugins=spec, reader=s.reader, path=str(s.path), options=s.options)
    # a collected result ('<result>@<step>') that failed is only missing, it blocks nothing
    blocked = [d for d in s.reads + [st for r, st in s.upstream.items() if "@" not in r]
               if d in outcome.failed or outcome.status.get(d) == "skipped"]
    if blocked:
        outcome.failed[s.name] = f"skipped: needs {', '.join(blocked)}, which failed"
        outcome.status[s.name] = "skipped"
        return None
    cached = store.get_result(s.key)
    if cached is not None:
        cached.info.update(_step_context(s, scene))
        outcome.results[s.name] = cached
        outcome.cached.append(s.name)
        outcome.status[s.name] = "cached"
        return None
    measurements = _step_measurements(s, outcome)
    if s.analysis.min_inputs and len(measurements) < s.analysis.min_inputs:
        outcome.failed[s.name] = str(InputError(
            f"step {s.name}: analysis {s.analysis.name} needs at least {s.analysis.min_inputs} "
            f"measurement(s) of {', '.join(s.analysis.inputs)}, got {len(measurements)}", scene.path))
        outcome.status[s.name] = "failed"
        return None
    results = {r: outcome.results[st] for r, st in s.upstream.items() if st in outcome.results}
    return Job(kind="analysis", name=s.name, plugins=spec, analysis=s.analysis.name, params=s.params,
               measurements=measurements, results=results, scene=scene.context)


def _step_measurements(s: AnalysisStep, outcome: Outcome) -> list:
    return [m for r in s.reads for m in outcome.measurements.get(r.split(":", 1)[1], [])
            if s.analysis.accepts(m.kind)]


def _finish_step(store, s, scene, outcome: Outcome, answer, keys: dict[str, str], store_it: bool = True) -> None:
    """Record a computed step (storing it once, for the first plan that asked for it). An analysis
    is stored under its exact key: its base and only the upstream results it read."""
    if not answer.ok:
        outcome.failed[s.name] = answer.error
        outcome.status[s.name] = "failed"
        return
    if isinstance(s, ReadStep):
        _label(answer.value, s.condition)
        if store_it:
            store.put_measurements(s.key, s.name, s.reader, s.reader_version, answer.value)
        outcome.measurements[s.input_id] = answer.value
        (outcome.executed_reads if store_it else outcome.cached_reads).append(s.name)
        outcome.status[s.name] = "executed" if store_it else "cached"
        return
    result = answer.value
    used = sorted(set(answer.used_results) & set(s.upstream))
    s.key = exact_key(s.base_key, {r: keys.get(s.upstream[r], "") for r in used})
    if store_it:
        result.info = _info(s.analysis, s.params, _step_measurements(s, outcome), answer.seconds)
        result.info.update(_step_context(s, scene))
        result.info["used_results"] = used
        # which results it read, under its base key: the next plan computes the exact key from it
        store.put_result(_deps_key(s.base_key), s.name, s.analysis.name, s.analysis.version,
                         Result(data={"used": used}))
        store.put_result(s.key, s.name, s.analysis.name, s.analysis.version, result)
    outcome.results[s.name] = result
    # another variant's identical step (same key) reuses the stored result, as a later run would
    (outcome.executed if store_it else outcome.cached).append(s.name)
    outcome.status[s.name] = "executed" if store_it else "cached"


# --- sweeps --------------------------------------------------------------------------------------

@dataclass
class SweepOutcome:
    """The variants of a sweep scene, each with its own ``Outcome``; one store, one report."""

    variants: list                  # labfric.sweep.Variant
    outcomes: list[Outcome]
    store_path: Path | None = None
    results_json: dict[str, Any] = field(default_factory=dict)
    written: list[Path] = field(default_factory=list)
    timing: dict[str, float] = field(default_factory=dict)
    report_stats: dict[str, Any] = field(default_factory=dict)

    @property
    def plan_errors(self) -> dict[str, str]:
        return {f"{v.name}: {k}": e for v, o in zip(self.variants, self.outcomes) for k, e in o.plan_errors.items()}

    @property
    def executed(self) -> list[str]:
        return [f"{v.name}: {s}" for v, o in zip(self.variants, self.outcomes) for s in o.executed]

    @property
    def cached(self) -> list[str]:
        return [f"{v.name}: {s}" for v, o in zip(self.variants, self.outcomes) for s in o.cached]

    @property
    def failed(self) -> dict[str, str]:
        return {f"{v.name}: {k}": e for v, o in zip(self.variants, self.outcomes) for k, e in o.failed.items()}

    def plan_text(self) -> str:
        return "\n\n".join(f"variant {v.name}\n{o.plan_text()}" for v, o in zip(self.variants, self.outcomes))


def run_sweep(reg, scene_path, raw: dict[str, Any], out: str | None = None, only: list[str] | None = None,
              plan_only: bool = False, store_path: str | None = None, report: bool = True, progress: bool = True,
              jobs: int | None = None, scheduler: str | None = None) -> SweepOutcome:
    """Every variant of a ``[sweep]`` scene (``labfric.sweep``) in one store: a step that is the
    same in several variants is computed once; the steps of all variants share the executor."""
    from labfric.store import ResultStore
    from labfric.sweep import expand_sweep, sweep_settings

    t_start = time.perf_counter()
    path = Path(scene_path)
    variants = expand_sweep(raw, path)
    first = variants[0].scene
    plans = [plan_scene(reg, v.scene, only) for v in variants]
    out_dir = Path(out) if out else (first.out_dir or Path("labfric-out"))
    store_file = Path(store_path) if store_path else (first.store or out_dir / "labfric-store.sqlite")
    outcomes = [Outcome(plan=p, store_path=store_file) for p in plans]
    sweep = SweepOutcome(variants=variants, outcomes=outcomes, store_path=store_file)
    if plan_only:
        _plan_status(store_file, outcomes)
        return sweep

    inputs = sorted({str(i.file) for v in variants for i in v.scene.inputs} | {str(path)})
    _check_outputs(out_dir, store_file, report, bool(store_path or first.store), inputs)
    store = ResultStore(store_file)
    bar = Progress(sum(len(p.steps) for p in plans), progress)
    t_steps = time.perf_counter()
    try:
        all_keys = execute_plans(reg, store, [(p, v.scene, o) for p, v, o in zip(plans, variants, outcomes)],
                                 jobs=jobs, scheduler=scheduler, bar=bar)
    finally:
        bar.close()
        store.close()
    mode, settings = sweep_settings(raw, path)
    computed = {s.key for p, o in zip(plans, outcomes) for s in p.steps if o.status.get(s.name) == "executed"}
    sweep.results_json = jsonable({
        "labfric_version": __version__,
        "scene": {"name": first.name.split(" [", 1)[0], "file": str(path)},
        "sweep": {"mode": mode, "settings": settings, "variants": len(variants),
                  "steps_computed": len(computed),
                  "steps_in_variants": sum(len(p.steps) for p in plans)},
        "store": str(store_file.resolve()),
        "failed_steps": [{"variant": v.name, "step": k, "error": e}
                         for v, o in zip(variants, outcomes) for k, e in o.failed.items()],
        "variants": [{"name": v.name, "settings": v.settings, **_results_json(v.scene, p, o, k)}
                     for v, p, o, k in zip(variants, plans, outcomes, all_keys)],
    })
    from labfric.sweep_report import write_sweep_outputs

    t_report = time.perf_counter()
    sweep.written = write_sweep_outputs(out_dir, sweep, reg, report=report)
    sweep.timing = {"setup_s": t_steps - t_start, "steps_s": t_report - t_steps,
                    "report_s": time.perf_counter() - t_report, "total_s": time.perf_counter() - t_start}
    return sweep


def _results_json(scene, plan: Plan, outcome: Outcome, keys: dict[str, str]) -> dict[str, Any]:
    inputs = []
    for s in plan.steps:
        if isinstance(s, ReadStep):
            ms = outcome.measurements.get(s.input_id, [])
            inputs.append({"id": s.input_id, "file": str(s.path), "reader": s.reader,
                           "reader_version": s.reader_version, "options": s.options,
                           "sha256": ms[0].provenance.sha256 if ms and ms[0].provenance else None,
                           "measurements": [m.summary() for m in ms]})
    return jsonable({
        "labfric_version": __version__,
        "scene": {"name": scene.name, "file": str(scene.path), "material": scene.material,
                  "substrate": scene.substrate, "conditions": scene.conditions},
        "requested": plan.requested,
        "plan": [s.name for s in plan.steps],
        "executed_steps": outcome.executed,
        "cached_steps": outcome.cached,
        "executed_reads": outcome.executed_reads,
        "cached_reads": outcome.cached_reads,
        "failed_steps": [{"step": k, "error": v} for k, v in outcome.failed.items()],
        "store": str(Path(outcome.store_path).resolve()) if outcome.store_path else None,
        "keys": keys,
        "inputs": inputs,
        "results": {name: r.to_json() for name, r in outcome.results.items()},
    })
