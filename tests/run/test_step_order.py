"""The order in which a pool starts ready steps (``labfric.run.execute``): the longest expected
chain first, and a step with its own pool of workers alone on the cores. The expected orders are
worked out by hand from the little graphs below, not taken from a run."""

from __future__ import annotations

from pathlib import Path

from labfric.run.execute import (POOL_STEP_COST, cores_busy, critical_chains, start_most_critical,
                                 step_cores)
from labfric.run.plan import AnalysisStep, Plan, ReadStep


def _step(name, reads=(), upstream=(), workers=None):
    params = {} if workers is None else {"workers": workers}
    return AnalysisStep(name=name, analysis=None, params=params, reads=list(reads),
                        upstream={u: u for u in upstream}, key=f"key-{name}")


def _demo_like():
    """The demo's shape: a read feeds a short step and the material chain mastering -> prony, and
    prony a step with its own pool (the granite ladder) and an ordinary one; each of those one
    more step after it."""
    read = ReadStep(name="read:dma", input_id="dma", path=Path("dma.txt"), reader="r", reader_version="1",
                    options={}, key="key-read")
    steps = [read,
             _step("indentation", reads=["read:dma"]),
             _step("mastering", reads=["read:dma"]),
             _step("prony", upstream=["mastering"]),
             _step("hysteresis", upstream=["prony"]),
             _step("granite", upstream=["prony"], workers=2),
             _step("adhesion", upstream=["hysteresis"]),
             _step("adhesion_granite", upstream=["granite"])]
    return Plan(steps=steps, requested=[s.name for s in steps])


def _ready(plan, *names):
    return {plan.by_name(n).key: (None, None, [(0, plan.by_name(n))]) for n in names}


def test_the_chains_are_the_longest_paths_to_the_end_with_a_pool_step_counted_long():
    plan = _demo_like()
    chains = critical_chains([(plan, None, None)])
    long = POOL_STEP_COST
    assert chains[(0, "adhesion_granite")] == 1.0
    assert chains[(0, "granite")] == long + 1.0
    assert chains[(0, "hysteresis")] == 2.0
    assert chains[(0, "prony")] == 1.0 + long + 1.0
    assert chains[(0, "mastering")] == 2.0 + long + 1.0
    assert chains[(0, "indentation")] == 1.0
    assert chains[(0, "read:dma")] == 3.0 + long + 1.0


def test_the_critical_step_starts_first_even_when_it_became_ready_last():
    """A FIFO pool ran 'indentation' (ready first) before 'mastering'; a free core now goes to
    mastering, the head of the longest chain, and one job more waits in the pool's queue."""
    plan = _demo_like()
    chains = critical_chains([(plan, None, None)])
    ready = _ready(plan, "indentation", "mastering")
    assert start_most_critical(ready, {}, chains, 1) == ["key-mastering", "key-indentation"]
    busy = {"key-hysteresis": (None, [(0, plan.by_name("hysteresis"))])}
    assert start_most_critical(ready, busy, chains, 1) == ["key-mastering"]
    busy["key-adhesion"] = (None, [(0, plan.by_name("adhesion"))])
    assert start_most_critical(ready, busy, chains, 1) == []


def test_a_step_with_its_own_pool_starts_on_one_free_core_and_then_keeps_the_others_free():
    plan = _demo_like()
    chains = critical_chains([(plan, None, None)])
    granite, hysteresis = plan.by_name("granite"), plan.by_name("hysteresis")
    assert step_cores(granite) == 2 and step_cores(hysteresis) == 1
    ready = _ready(plan, "hysteresis", "granite")
    # both cores free: granite (the longer chain) starts and takes both; hysteresis waits
    assert start_most_critical(ready, {}, chains, 2) == ["key-granite"]
    # one core busy with another step: granite still starts, on the free one; and with both busy
    # it goes to the pool's queue, ahead of anything else
    other = {"key-indentation": (None, [(0, plan.by_name("indentation"))])}
    assert start_most_critical(ready, other, chains, 2) == ["key-granite"]
    other["key-adhesion"] = (None, [(0, plan.by_name("adhesion"))])
    assert start_most_critical(ready, other, chains, 2) == ["key-granite"]
    # ... but not behind a job already waiting there, and nothing goes ahead of it
    other["key-adhesion_granite"] = (None, [(0, plan.by_name("adhesion_granite"))])
    assert start_most_critical(ready, other, chains, 2) == []
    # while granite computes it counts as its two workers: nothing else starts beside it
    running = {"key-granite": (None, [(0, granite)])}
    assert cores_busy(running) == 2
    assert start_most_critical(_ready(plan, "hysteresis"), running, chains, 2) == []
    # a pool of four cores has two left beside it (and no queue while it computes)
    assert start_most_critical(_ready(plan, "hysteresis", "indentation", "adhesion"), running, chains, 4) == \
        ["key-hysteresis", "key-indentation"]


def test_equal_chains_keep_the_order_they_became_ready_in():
    plan = Plan(steps=[_step(n) for n in ("a", "b", "c")], requested=["a", "b", "c"])
    chains = critical_chains([(plan, None, None)])
    assert start_most_critical(_ready(plan, "c", "a", "b"), {}, chains, 1) == ["key-c", "key-a"]


TIMED_PLUGIN = '''\
"""Test plugin: a step that records when it ran (and on which process), sleeping a while."""
import os
import time
from pathlib import Path

from labfric import hookimpl
from labfric.analysis import Analysis, Parameter, Result


def _timed(inputs, params):
    start = time.time()
    time.sleep(params["seconds"])
    Path(params["log"]).write_text(f"{start} {time.time()}")
    return Result(data={"seconds": params["seconds"]})


@hookimpl
def register_analyses():
    return [Analysis(name="timed", function=_timed, uses=("timed",), named_only=("timed",), parameters=(
        Parameter("seconds", 0.1, "s", "how long"), Parameter("log", "", type="str"),
        Parameter("workers", 1, "", "cores it says it keeps busy", type="int")))]
'''


def test_a_run_starts_the_pool_step_first_and_alone(cli, tmp_path):
    """Through ``labfric run --jobs 2``: three ordinary steps in front of a step with
    ``workers = 2`` in the scene; the pool step heads the longest chain (a step after it), so it
    starts first, and no ordinary step runs while it does."""
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    (plugins / "timed.py").write_text(TIMED_PLUGIN, encoding="utf-8")
    logs = {name: tmp_path / f"{name}.log" for name in ("a", "b", "c", "pool", "after")}
    lines = []
    for name in ("a", "b", "c", "pool"):
        workers = ", workers = 2" if name == "pool" else ""
        lines += [f"[steps.{name}]", 'analysis = "timed"',
                  f'params = {{ seconds = 0.4, log = "{logs[name].as_posix()}"{workers} }}']
    lines += ["[steps.after]", 'analysis = "timed"', 'results = { timed = "pool" }',
              f'params = {{ seconds = 0.05, log = "{logs["after"].as_posix()}" }}']
    scene = tmp_path / "scene.toml"
    scene.write_text("\n".join(lines) + "\n", encoding="utf-8")
    r = cli("--plugins-dir", plugins, "run", scene, "--out", tmp_path / "out", "--no-report", "--jobs", "2")
    assert r.code == 0, r.err
    spans = {name: tuple(map(float, path.read_text().split())) for name, path in logs.items()}
    pool = spans["pool"]
    assert all(pool[0] <= spans[n][0] for n in "abc")          # it started first
    for n in "abc":                                            # and alone
        assert spans[n][1] <= pool[0] + 1e-3 or spans[n][0] >= pool[1] - 1e-3, (n, spans[n], pool)
