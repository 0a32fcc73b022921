"""Executing plans: each step once the steps it depends on are done, under its exact key; a step
found in the results store is taken from it, the others are computed on the executor
(``labfric.run.executor``) and stored. A step that fails skips only the steps that depend on it.
"""

from __future__ import annotations

import functools
from typing import Any

from labfric.errors import InputError
from labfric.run.outcome import Outcome, result_info
from labfric.run.plan import AnalysisStep, Plan, ReadStep
from labfric.run.progress import Progress


def _deps(s) -> list[str]:
    return [] if isinstance(s, ReadStep) else s.reads + list(s.upstream.values())


def execute_plans(reg, store, runs: list[tuple[Plan, Any, Outcome]], jobs: int | None = None,
                  scheduler: str | None = None, bar: "Progress | None" = None,
                  labels: list[str] | None = None, when_idle=None) -> list[dict[str, str]]:
    """Compute the steps of one or several plans (the variants of a sweep) into their outcomes;
    returns each plan's step keys. A step runs once the steps it depends on are done, under the key
    the plan gave it (``labfric.run.keys``); the same key in several plans is computed once;
    independent steps run at the same time on the executor (``labfric.run.executor``).
    ``labels``: each plan's name in the progress lines (a sweep's variant labels): a step is shown
    as 'hysteresis [H-CB80, 0.1 MPa]', and what a step computed once for several variants says
    about itself carries the first variant's label. ``when_idle``: called in this process (its main
    thread) while a worker of the pool has nothing to do and others still compute, when the wait
    begins and then every ``IDLE_POLL_S`` (a report's warm-up and its sections of finished steps,
    ``labfric.report.early``: otherwise they sit behind the last step); never in a serial run."""
    from labfric.run.executor import Answer, PluginSpec, make_executor, seed_registry

    spec = PluginSpec(dirs=tuple(str(d) for d in getattr(reg, "plugin_dirs", ())))
    seed_registry(spec, reg)  # this process and the children it forks use the registry as built
    executor = make_executor(jobs, scheduler)
    bar = bar or Progress(0, False)
    pending = [(i, s) for i, (plan, _, _) in enumerate(runs) for s in plan.steps]
    keys: list[dict[str, str]] = [{} for _ in runs]
    done: set[tuple[int, str]] = set()
    running: dict[str, tuple[Any, list[tuple[int, Any]]]] = {}
    # a pool's ready jobs wait here for a free core and go most critical first (start_most_critical)
    ready: dict[str, tuple[Any, Any, list[tuple[int, Any]]]] = {}
    chain = critical_chains(runs) if executor.workers > 1 else {}
    # a pool's finished results go to the store after the next jobs have started, and only while
    # no worker waits for its next job (the workers compute while this process writes, 20 ms a
    # step on the demo); a serial run stores at once
    writes: list | None = [] if executor.workers > 1 else None

    def where(i: int, s) -> str:
        """The step as the progress lines name it: with its variant in a sweep."""
        label = labels[i] if labels and i < len(labels) else ""
        return f"{s.name} [{label}]" if label else s.name

    def collect(key: str) -> None:
        """Record the finished computation of ``key`` in every plan waiting for it."""
        future, waiters = running.pop(key)
        try:
            answer = future.result()
        except Exception as exc:  # a worker process died (killed, out of memory) or was lost
            answer = Answer(False, error=f"the worker computing it was lost: {type(exc).__name__}: {exc}")
        for n, (i, s) in enumerate(waiters):
            _, scene, outcome = runs[i]
            _finish_step(store, s, scene, outcome, answer, store_it=n == 0, writes=writes)
            keys[i][s.name] = s.key
            done.add((i, s.name))
            outcome.seconds[s.name] = answer.seconds
            bar.finished(where(i, s), outcome.status.get(s.name, ""), answer.seconds)

    try:
        while pending or running or ready:
            progressed = True
            while progressed:
                progressed, waiting = False, []
                for i, s in pending:
                    if not all((i, d) in done for d in _deps(s)):
                        waiting.append((i, s))
                        continue
                    progressed = True
                    if s.key in running or s.key in ready:  # the same computation for another variant
                        (running.get(s.key) or ready[s.key])[-1].append((i, s))
                        continue
                    _, scene, outcome = runs[i]
                    bar.step(where(i, s))
                    job = _begin_step(store, s, scene, outcome, spec)
                    if job is None:
                        keys[i][s.name] = s.key
                        done.add((i, s.name))
                        outcome.seconds[s.name] = 0.0
                        bar.finished(where(i, s), outcome.status.get(s.name, ""), 0.0)
                    elif executor.workers == 1:
                        say = functools.partial(bar.say, where=where(i, s))
                        running[s.key] = (executor.submit(job, say=say), [(i, s)])
                        # computed already, in this process: store it before the next step
                        # starts, so that a run killed at any point keeps what it finished
                        collect(s.key)
                    else:
                        ready[s.key] = (job, functools.partial(bar.say, where=where(i, s)), [(i, s)])
                pending = waiting
            for key in start_most_critical(ready, running, chain, executor.workers):
                job, say, waiters = ready.pop(key)
                running[key] = (executor.submit(job, say=say), waiters)
            while writes and not any(future.done() for future, _ in running.values()):
                writes.pop(0)()  # a finished step's worker waits for none of them
            if not running:
                continue
            idle = when_idle if executor.workers > 1 and cores_busy(running) < executor.workers else None
            by_future = {id(future): key for key, (future, _) in running.items()}
            for future in _wait_any(executor, [future for future, _ in running.values()], idle):
                collect(by_future[id(future)])
    finally:
        while writes:  # a run stopped by an error keeps what it finished
            writes.pop(0)()
        executor.close()
    for plan, _, outcome in runs:
        _in_plan_order(plan, outcome)
    return keys


#: what a step is expected to cost in the critical-path rule, in units of an ordinary step: one
#: that runs its own pool of workers (``params.workers`` > 1: the hysteresis ladder on a measured
#: profile) is a long one, its author asked for the cores (the demo's hysteresis_granite: 3.7 s
#: against 0.1-1.7 s for the others). The store records no seconds per step name that a new key
#: could look up, so the cost is declared, not measured.
POOL_STEP_COST = 10.0


def step_cores(s) -> int:
    """The cores a step keeps busy while it computes: its own pool's workers, else one."""
    params = getattr(s, "params", None) or {}
    try:
        return max(1, int(params.get("workers") or 1))
    except (TypeError, ValueError):
        return 1


def critical_chains(runs: list[tuple[Plan, Any, Outcome]]) -> dict[tuple[int, str], float]:
    """Per step (plan index, name): the expected cost of the longest chain of steps that starts
    with it (its own cost, ``POOL_STEP_COST`` for a step with its own pool, 1 otherwise, plus
    the longest chain among the steps that wait for it). The steps are in dependency order in
    each plan, so one pass from the end suffices."""
    chains: dict[tuple[int, str], float] = {}
    for i, (plan, _, _) in enumerate(runs):
        after: dict[str, float] = {}  # per step: the longest chain among the steps waiting for it
        for s in reversed(plan.steps):
            own = POOL_STEP_COST if step_cores(s) > 1 else 1.0
            chains[(i, s.name)] = own + after.get(s.name, 0.0)
            for d in _deps(s):
                after[d] = max(after.get(d, 0.0), chains[(i, s.name)])
    return chains


def _job_cores(waiters: list) -> int:
    """The cores one computation keeps busy: the most of the steps waiting for it (one key, one job)."""
    return max(step_cores(s) for _, s in waiters)


def cores_busy(running: dict) -> int:
    """The cores the running computations keep busy (a step with its own pool counts its workers)."""
    return sum(_job_cores(waiters) for _, waiters in running.values())


def start_most_critical(ready: dict, running: dict, chains: dict, workers: int) -> list[str]:
    """Which of the ``ready`` jobs (key -> (job, say, waiters)) to start now on a pool of
    ``workers``: the longest expected chain first (``critical_chains``), while a core is free, and
    one job more to wait in the pool's queue (a worker that finishes a step starts it at once,
    instead of idling while this process stores the result and chooses the next: 5 ms a step
    on a sweep of small steps). All ready jobs used to go to the pool at once in plan order, and
    a pool takes them first in first out: a step on the critical path that became ready later
    (the demo's prony, after mastering) waited behind the shorter steps queued before it.
    A step with its own pool (``step_cores`` > 1) goes to the pool when no job waits in its queue
    (it starts as soon as a core is free); while it computes it counts as its workers and nothing
    else starts or waits beside it (its two workers and a third process on 2 cores made the demo's
    granite step 5.1 s against 3.7 s alone). No job goes ahead of a more critical one that must
    wait. Ties keep the order the steps became ready in (the plan's)."""
    order = sorted(ready, key=lambda key: -max(chains.get((i, s.name), 1.0) for i, s in ready[key][2]))
    busy, start = cores_busy(running), []
    pooled = any(_job_cores(waiters) > 1 for _, waiters in running.values())
    for key in order:
        cores = _job_cores(ready[key][2])
        if cores > 1 and (busy > workers or pooled):
            break
        if cores == 1 and busy >= workers + (0 if pooled else 1):
            break
        start.append(key)
        busy += cores
        pooled = pooled or cores > 1
    return start


#: how often ``when_idle`` is called while a worker of a local pool is free
IDLE_POLL_S = 0.05


def _wait_any(executor, futures: list, when_idle=None) -> list:
    """The futures that are done (at least one). With ``when_idle`` (a pool worker is free), it is
    called in this thread before waiting, and on the local pool every ``IDLE_POLL_S`` while waiting;
    the pool's progress messages are passed on meanwhile, as ``wait_any`` does."""
    if when_idle is None:
        return executor.wait_any(futures)
    # in this (the main) thread: a thread importing while a process forks could deadlock
    when_idle()
    drain = getattr(executor, "drain", None)
    if getattr(executor, "name", "") != "local" or drain is None:
        return executor.wait_any(futures)
    from concurrent.futures import FIRST_COMPLETED, wait

    while True:
        done, _ = wait(futures, timeout=IDLE_POLL_S, return_when=FIRST_COMPLETED)
        drain()
        if done:
            return list(done)
        when_idle()


def _in_plan_order(plan: Plan, outcome: Outcome) -> None:
    """Steps finish in any order on several processes; what is reported follows the plan, so that
    two runs of one scene give the same results.json whatever finished first."""
    rank = {s.name: i for i, s in enumerate(plan.steps)}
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
    from labfric.run.executor import Job

    if isinstance(s, ReadStep):
        if s.error:
            outcome.set_status(s.name, "failed", s.error)
            return None
        cached = store.get_measurements(s.key)
        if cached is not None:
            _label(cached, s.condition)
            outcome.measurements[s.input_id] = cached
            outcome.set_status(s.name, "cached")
            return None
        return Job(kind="read", name=s.name, plugins=spec, reader=s.reader, path=str(s.path), options=s.options)
    # a collected result ('<result>@<step>') that failed is only missing, it blocks nothing
    blocked = [d for d in s.reads + [st for r, st in s.upstream.items() if "@" not in r]
               if outcome.status.get(d) in ("failed", "skipped")]
    if blocked:
        outcome.set_status(s.name, "skipped", f"skipped: needs {', '.join(blocked)}, which failed")
        return None
    cached = store.get_result(s.key)
    if cached is not None:
        cached.info.update(_step_context(s, scene))
        outcome.results[s.name] = cached
        outcome.set_status(s.name, "cached")
        return None
    measurements = _step_measurements(s, outcome)
    problem = s.analysis.too_few_inputs(len(measurements))
    if problem:
        outcome.set_status(s.name, "failed", str(InputError(f"step {s.name}: {problem}", scene.path)))
        return None
    results = {r: outcome.results[st] for r, st in s.upstream.items() if st in outcome.results}
    return Job(kind="analysis", name=s.name, plugins=spec, analysis=s.analysis.name, params=s.params,
               measurements=measurements, results=results, scene=scene.context)


def _step_measurements(s: AnalysisStep, outcome: Outcome) -> list:
    return [m for r in s.reads for m in outcome.measurements.get(r.split(":", 1)[1], [])
            if s.analysis.accepts(m.kind)]


def _finish_step(store, s, scene, outcome: Outcome, answer, store_it: bool = True, writes: list | None = None) -> None:
    """Record a computed step (storing it once, for the first plan that asked for it; another
    variant's identical step reuses the stored result, as a later run would). ``writes``: where
    the store writes go to be made later (``execute_plans``), None: made now."""
    def later(write, *args) -> None:
        writes.append(functools.partial(write, *args)) if writes is not None else write(*args)

    if not answer.ok:
        outcome.set_status(s.name, "failed", answer.error)
        return
    if isinstance(s, ReadStep):
        _label(answer.value, s.condition)
        if store_it:
            later(store.put_measurements, s.key, s.name, s.reader, s.reader_version, answer.value)
        outcome.measurements[s.input_id] = answer.value
        outcome.set_status(s.name, "executed" if store_it else "cached")
        return
    result = answer.value
    if store_it:
        result.info = result_info(s.analysis, s.params, _step_measurements(s, outcome), answer.seconds)
        result.info.update(_step_context(s, scene))
        # what it was given, which is what its key covers (kept under the name the runs before
        # declared reads used, so stored results read the same)
        result.info["used_results"] = sorted(s.upstream)
        later(store.put_result, s.key, s.name, s.analysis.name, s.analysis.version, result)
    outcome.results[s.name] = result
    outcome.set_status(s.name, "executed" if store_it else "cached")
