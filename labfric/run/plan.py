"""Planning a scene: which steps run, in which order, under which keys.

A scene runs like pytest fixtures: each analysis names what it needs, the planner takes the closure
of what the requested outputs need (adding a needed analysis the scene does not configure, with its
defaults), orders it, and gives every step its content key (``labfric.run.keys``). Nothing is
computed here; of the input files only what decides the plan is looked at (does it exist, which
reader takes it, its content hash). ``plan_scene`` wires four parts, each usable on its own:

1. ``StepGraph.of_scene``: the scene's steps with their analyses, the ``results`` wiring checked;
2. ``requested_steps``: the step names the run must produce ([outputs] results, ``--only``, or all);
3. ``closure``: the steps those need, depth first, with the upstream results each one is given;
4. ``ReadSteps`` and ``analysis_step``: the read steps of the inputs the closure consumes, and each
   analysis step with its keys.

An input no requested step consumes is neither read nor checked: ``Plan.unused`` names it (``--plan``
lists it). Only a run of the whole scene with ``show_inputs = "all"`` reads every input, because
its report shows them all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from labfric.analysis import Analysis
from labfric.errors import InputError, LabfricError, UsageError
from labfric.measurement import sha256_path
from labfric.run.keys import analysis_base_key, analysis_key, read_key, scene_context_key, unreadable_key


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
    upstream: dict[str, str]  # result name ('<result>@<step>' for collects) -> step name: what it is given
    implicit: bool = False
    key: str = ""  # labfric.run.keys.analysis_key: the base and the keys of the upstream steps
    base_key: str = ""  # everything but the upstream results' keys


@dataclass
class Plan:
    steps: list  # ReadStep | AnalysisStep, in execution order
    requested: list[str]
    #: input id -> why it is not read ('no requested step takes it', or why it could not be looked at)
    unused: dict[str, str] = field(default_factory=dict)

    def by_name(self, name: str):
        return next(s for s in self.steps if s.name == name)


# --- 1. the steps and their wiring ---------------------------------------------------------------

@dataclass
class StepGraph:
    """The scene's steps by name with their analyses; ``provider`` adds a needed analysis the scene
    does not configure as an implicit step (run with its defaults)."""

    reg: Any
    scene: Any
    steps: dict[str, Any]  # name -> labfric.run.scene.SceneStep
    analyses: dict[str, Analysis]
    _params: dict[str, dict[str, Any]] = field(default_factory=dict)

    @classmethod
    def of_scene(cls, reg, scene) -> "StepGraph":
        """The scene's steps, each naming an analysis that exists, their ``results`` tables checked
        against what the analyses take and provide (``check_wiring``)."""
        steps = dict(scene.steps)
        analyses: dict[str, Analysis] = {}
        for name, s in steps.items():
            try:
                analyses[name] = reg.analysis(s.analysis)
            except UsageError as exc:
                raise InputError(f"[steps.{name}]: {exc}", scene.path) from None
        graph = cls(reg=reg, scene=scene, steps=steps, analyses=analyses)
        graph.check_wiring()
        return graph

    def check_wiring(self) -> None:
        """Each ``results = { slot = "step" }`` names a result the analysis takes, provided by that step."""
        known_results = sorted({e.obj.provides for e in self.reg.analyses.values()})
        for name, s in self.steps.items():
            analysis = self.analyses[name]
            takes = list(analysis.needs) + list(analysis.uses)
            for slot, target in s.results.items():
                if slot not in takes:
                    what = "not a result any analysis provides" if slot not in known_results else \
                        f"a result analysis {analysis.name} does not use"
                    raise InputError(f"[steps.{name}] results: {slot!r} is {what}; {analysis.name} takes "
                                     f"{', '.join(takes) or 'no results'}", self.scene.path)
                if target in self.steps and self.analyses[target].provides != slot:
                    raise InputError(f"[steps.{name}] results: {slot} = {target!r}, but step {target!r} provides "
                                     f"{self.analyses[target].provides!r}, not {slot!r}", self.scene.path)

    def params(self, name: str) -> dict[str, Any]:
        """The step's resolved parameters (defaults < scene tables < the step's params)."""
        if name not in self._params:
            step, analysis = self.steps[name], self.analyses[name]
            try:
                self._params[name] = analysis.resolve_parameters(step.params, self.scene.context)
            except UsageError as exc:
                raise InputError(f"[steps.{name}]: {exc}", self.scene.path) from None
        return self._params[name]

    def find(self, name: str, result_name: str) -> str | None:
        """The step that gives step ``name`` its ``result_name``: the one its ``results`` table
        names, else the only step providing it (several: an error that names the fix), else None."""
        step = self.steps[name]
        if result_name in step.results:
            target = step.results[result_name]
            if target not in self.steps:
                raise InputError(f"[steps.{name}] results: no step named {target!r} (steps: "
                                 f"{', '.join(self.steps)})", self.scene.path)
            return target
        found = [n for n, a in self.analyses.items() if a.provides == result_name and n != name]
        if len(found) > 1:
            raise InputError(f"several steps provide {result_name!r} ({', '.join(found)}); say which one in "
                             f"[steps.{name}] results = {{ {result_name} = \"...\" }}", self.scene.path)
        return found[0] if found else None

    def provider(self, name: str, result_name: str) -> str:
        """``find``, or for a result no step provides, a new implicit step of the analysis that does."""
        from labfric.run.scene import SceneStep

        found = self.find(name, result_name)
        if found is not None:
            return found
        try:
            analysis = next(e.obj for e in self.reg.analyses.values() if e.obj.provides == result_name)
        except StopIteration:
            raise InputError(f"[steps.{name}] needs the result {result_name!r}, which no analysis "
                             "provides", self.scene.path) from None
        self.steps[result_name] = SceneStep(name=result_name, analysis=analysis.name, implicit=True)
        self.analyses[result_name] = analysis
        return result_name

    def optional(self, name: str) -> list[str]:
        """The ``uses`` of step ``name``'s analysis that it may be given: all of them but the
        ``named_only`` ones its ``results`` table does not name."""
        analysis, named = self.analyses[name], self.steps[name].results
        return [r for r in analysis.uses if r not in analysis.named_only or r in named]

    def given(self, name: str) -> dict[str, str]:
        """What step ``name`` is given: result slot -> step (see ``labfric.run.keys``)."""
        analysis = self.analyses[name]
        declared = analysis.results_read(self.params(name))
        ups: dict[str, str] = {r: self.provider(name, r) for r in analysis.needs}
        for r in self.optional(name):
            if declared is None or r in declared:
                p = self.find(name, r)
                if p is not None:
                    ups[r] = p
        anchor = ups.get(analysis.collects_with) if analysis.collects_with else None
        for r in analysis.collects:
            if declared is not None and r not in declared:
                continue
            for n in [n for n, a in self.analyses.items() if a.provides == r and n != name]:
                if anchor is None or self.depends_on(n, anchor):
                    ups[f"{r}@{n}"] = n
        return ups

    def depends_on(self, name: str, target: str, _seen: set[str] | None = None) -> bool:
        """Whether step ``name`` is built on step ``target`` (directly or through other steps); a
        lookup only: it adds no implicit step."""
        seen = _seen if _seen is not None else set()
        if name in seen:
            return False
        seen.add(name)
        analysis = self.analyses[name]
        declared = analysis.results_read(self.params(name))
        for r in list(analysis.needs) + [u for u in self.optional(name) if declared is None or u in declared]:
            p = self.find(name, r)
            if p == target or (p is not None and self.depends_on(p, target, seen)):
                return True
        return False


# --- 2. and 3. what is requested, and what that needs --------------------------------------------

def requested_steps(graph: StepGraph, only: list[str] | None = None) -> list[str]:
    """The steps a run must produce: ``--only``, else the scene's [outputs] results, else every step;
    a result name stands for the one step providing it."""
    scene = graph.scene
    requested = list(only) if only else list(scene.outputs) if scene.outputs is not None else list(graph.steps)
    for k, r in enumerate(requested):
        if r not in graph.steps:
            alt = [n for n, a in graph.analyses.items() if a.provides == r]
            if len(alt) != 1:
                raise InputError(f"no step named {r!r} (steps: {', '.join(graph.steps) or 'none'})", scene.path)
            requested[k] = alt[0]
    return requested


def closure(graph: StepGraph, requested: list[str]) -> tuple[list[str], dict[str, dict[str, str]]]:
    """(steps in dependency order, step -> what it is given): depth first; a cycle is an error."""
    order: list[str] = []
    upstream: dict[str, dict[str, str]] = {}
    visiting: set[str] = set()

    def visit(name: str) -> None:
        if name in order:
            return
        if name in visiting:
            raise InputError(f"steps depend on each other in a cycle through {name!r}", graph.scene.path)
        visiting.add(name)
        ups = graph.given(name)
        for p in ups.values():
            visit(p)
        upstream[name] = ups
        visiting.discard(name)
        order.append(name)

    for r in requested:
        visit(r)
    return order, upstream


# --- 4. read steps and analysis steps with their keys --------------------------------------------

class ReadSteps:
    """The read step of each input, made when a planned step first consumes it."""

    def __init__(self, reg, scene):
        self.reg, self.scene = reg, scene
        self.by_id: dict[str, ReadStep] = {}
        self.kinds: dict[str, tuple[str, ...]] = {}

    def step(self, input_id: str) -> ReadStep:
        if input_id not in self.by_id:
            self.by_id[input_id] = self._make(self.scene.input(input_id))
        return self.by_id[input_id]

    def kinds_of(self, input_id: str) -> tuple[str, ...]:
        """The measurement kinds its reader gives (looking at the file only to detect the reader)."""
        if input_id not in self.kinds:
            inp = self.scene.input(input_id)
            try:
                self.kinds[input_id] = tuple(self._reader(inp).kinds)
            except LabfricError:
                self.kinds[input_id] = ()
        return self.kinds[input_id]

    def _reader(self, inp):
        if inp.reader:
            return self.reg.reader(inp.reader)
        if not inp.file.exists():
            raise InputError("no such file", inp.file)
        return self.reg.detect(inp.file)

    def _make(self, inp) -> ReadStep:
        try:
            if not inp.file.exists():
                raise InputError("no such file", inp.file)
            reader = self._reader(inp)
        except LabfricError as exc:
            # a bad input fails its own read step and what depends on it, not the whole scene
            self.kinds[inp.id] = ()
            return ReadStep(name=f"read:{inp.id}", input_id=inp.id, path=inp.file, reader="?", reader_version="?",
                            options=dict(inp.options), error=str(exc), key=unreadable_key(inp.file))
        self.kinds[inp.id] = tuple(reader.kinds)
        rs = ReadStep(name=f"read:{inp.id}", input_id=inp.id, path=inp.file, reader=reader.name,
                      reader_version=str(reader.version), options=dict(inp.options), condition=inp.condition)
        try:
            deps = [sha256_path(d) for d in reader.dependencies(inp.file, **inp.options) if Path(d).exists()]
        except Exception:  # a reader's dependency lookup must not stop the plan
            deps = []
        rs.key = read_key(sha256_path(inp.file), rs.reader, rs.reader_version, rs.options, deps, inp.condition)
        return rs


def input_ids(graph: StepGraph, name: str, reads: ReadSteps) -> list[str]:
    """The inputs a step consumes: those its scene table lists, else every input whose reader
    gives a kind the analysis accepts."""
    step, analysis = graph.steps[name], graph.analyses[name]
    if step.inputs is not None:
        return list(step.inputs)
    if not analysis.inputs:
        return []
    return [inp.id for inp in graph.scene.inputs if any(analysis.accepts(k) for k in reads.kinds_of(inp.id))]


def analysis_step(graph: StepGraph, name: str, given: dict[str, str], rsteps: list[ReadStep],
                  upstream_keys: dict[str, str]) -> AnalysisStep:
    """The planned step with its keys. File parameters are relative to the scene file, and their
    content is part of the key."""
    analysis, scene = graph.analyses[name], graph.scene
    params = dict(graph.params(name))
    key_params = dict(params)  # a file as the scene names it: a copied scene folder keeps its keys
    file_hashes = {}
    for p in analysis.parameters:
        value = params.get(p.name)
        if p.type == "path" and isinstance(value, str) and value:
            candidate = Path(value) if Path(value).is_absolute() else scene.path.parent / value
            if candidate.exists():
                params[p.name] = str(candidate)
                file_hashes[p.name] = sha256_path(candidate)
    s = AnalysisStep(name=name, analysis=analysis, params=params, reads=[r.name for r in rsteps],
                     upstream=dict(given), implicit=graph.steps[name].implicit)
    s.base_key = analysis_base_key(analysis, key_params, file_hashes, [r.key for r in rsteps], list(given),
                                   scene_context_key(analysis, scene.context))
    s.key = analysis_key(s.base_key, {r: upstream_keys[st] for r, st in given.items()})
    return s


def plan_scene(reg, scene, only: list[str] | None = None) -> Plan:
    """The plan of a scene run (see the module docstring)."""
    from labfric.run.scene import check_scene_tables

    check_scene_tables(scene, reg)  # a mistyped [conditions] key must not run with the default
    graph = StepGraph.of_scene(reg, scene)
    requested = requested_steps(graph, only)
    order, upstream = closure(graph, requested)
    reads = ReadSteps(reg, scene)
    plan_steps: list = []
    whole_scene = not only and scene.outputs is None
    if whole_scene and scene.show_inputs == "all":
        # the report shows every input file, so reading each is part of the requested output
        plan_steps += [reads.step(inp.id) for inp in scene.inputs]
    keys: dict[str, str] = {}
    for name in order:
        rsteps = [reads.step(i) for i in input_ids(graph, name, reads)]
        s = analysis_step(graph, name, upstream[name], rsteps, keys)
        keys[name] = s.key
        plan_steps += [r for r in rsteps if r not in plan_steps] + [s]
    unused = {inp.id: "no requested step takes it" + ("" if inp.file.exists() else " (and the file is missing)")
              for inp in scene.inputs if inp.id not in reads.by_id}
    return Plan(steps=plan_steps, requested=requested, unused=unused)


def plan_status(store_file: Path, outcomes: list) -> None:
    """What a run would do, step by step (``Outcome.planned``): 'error', 'cached' or 'to run'."""
    from labfric.run.store import ResultStore

    store = ResultStore(store_file) if store_file.is_file() else None
    try:
        for o in outcomes:
            for s in o.plan.steps:
                if isinstance(s, ReadStep) and s.error:
                    o.planned[s.name] = "error"
                elif store is not None and store.has(s.key):
                    o.planned[s.name] = "cached"
                else:
                    o.planned[s.name] = "to run"
    finally:
        if store is not None:
            store.close()
