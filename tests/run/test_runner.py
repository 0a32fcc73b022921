"""Scenes: the plan is the closure of what the outputs need, results come from the store on an
unchanged second run, a changed input recomputes only what depends on it, failures stay local."""

from __future__ import annotations

import re

import json
import shutil
import textwrap

import pytest

from labfric.errors import InputError


SCENE = """
[scene]
name = "test scene"
[conditions]
temperature_C = 20.0
[[inputs]]
id = "tsweep"
file = "ares_trios_text_sweeps.txt"
[[inputs]]
id = "fsweep"
file = "ares_lims_frequency_sweeps.txt"
[steps.glass_transition]
inputs = ["tsweep"]
[steps.tg_wide]
analysis = "glass_transition"
inputs = ["tsweep"]
params = {{ window = 5 }}
[outputs]
{outputs}
"""


@pytest.fixture
def scene_dir(tmp_path, samples):
    for name in ("ares_trios_text_sweeps.txt", "ares_lims_frequency_sweeps.txt"):
        shutil.copyfile(samples / name, tmp_path / name)
    return tmp_path


def _write(scene_dir, outputs='results = ["glass_transition", "tg_wide"]'):
    path = scene_dir / "scene.toml"
    path.write_text(SCENE.format(outputs=outputs))
    return path


def _results(out):
    return json.loads((out / "results.json").read_text())


def test_second_run_computes_nothing(cli, scene_dir):
    scene = _write(scene_dir)
    out = scene_dir / "out"
    assert cli("run", scene, "--out", out).code == 0
    first = _results(out)
    assert first["executed_steps"] == ["glass_transition", "tg_wide"]
    assert first["cached_steps"] == []
    r = cli("run", scene, "--out", out)
    assert r.code == 0, r.err
    second = _results(out)
    assert second["executed_steps"] == []
    assert second["cached_steps"] == ["glass_transition", "tg_wide"]
    assert second["executed_reads"] == []
    assert second["results"]["glass_transition"]["tg_tan_delta_C"] == first["results"]["glass_transition"]["tg_tan_delta_C"]
    for name in ("report.html", "results.xlsx", "results.json"):
        assert (out / name).stat().st_size > 0


def test_changing_one_input_recomputes_only_its_dependents(cli, scene_dir):
    scene = _write(scene_dir)
    out = scene_dir / "out"
    assert cli("run", scene, "--out", out).code == 0
    # a new export of the frequency sweeps: no requested step uses it, so it is not even read
    path = scene_dir / "ares_lims_frequency_sweeps.txt"
    path.write_text(path.read_text().replace("Operator\tlabfric sample generator", "Operator\tsomeone else"))
    assert cli("run", scene, "--out", out).code == 0
    res = _results(out)
    assert res["executed_steps"] == [] and res["executed_reads"] == []
    assert "read:fsweep" not in res["plan"] and list(res["unused_inputs"]) == ["fsweep"]
    # the temperature sweep changes: both Tg steps depend on it
    path = scene_dir / "ares_trios_text_sweeps.txt"
    path.write_bytes(path.read_bytes().replace(b"Operator\tlab", b"Operator\tlab2"))
    assert cli("run", scene, "--out", out).code == 0
    res = _results(out)
    assert res["executed_steps"] == ["glass_transition", "tg_wide"] and res["executed_reads"] == ["read:tsweep"]
    # a parameter change recomputes only that step
    scene.write_text(scene.read_text().replace("window = 5", "window = 4"))
    assert cli("run", scene, "--out", out).code == 0
    res = _results(out)
    assert res["executed_steps"] == ["tg_wide"] and res["cached_steps"] == ["glass_transition"]


def test_only_and_plan(cli, scene_dir):
    scene = _write(scene_dir)
    out = scene_dir / "out"
    r = cli("run", scene, "--out", out, "--plan")
    assert r.code == 0
    assert "read:tsweep" in r.out and "tg_wide" in r.out and "[to run]" in r.out
    assert not (out / "results.json").exists()  # a plan computes and writes nothing
    r = cli("run", scene, "--out", out, "--only", "tg_wide")
    assert r.code == 0
    res = _results(out)
    assert res["executed_steps"] == ["tg_wide"]
    assert res["plan"] == ["read:tsweep", "tg_wide"]  # the frequency sweeps are not needed
    r = cli("run", scene, "--out", out, "--plan")
    assert "tg_wide" in r.out and "[cached]" in r.out


#: two Tg steps, one on an input whose file is missing
ONE_INPUT_MISSING = """
    [[inputs]]
    id = "tsweep"
    file = "ares_trios_text_sweeps.txt"
    [[inputs]]
    id = "gone"
    file = "missing_export.txt"
    [steps.glass_transition]
    inputs = ["tsweep"]
    [steps.tg_of_missing]
    analysis = "glass_transition"
    inputs = ["gone"]
"""


def test_a_failing_step_does_not_lose_the_others(cli, scene_dir, write_scene):
    scene = write_scene(ONE_INPUT_MISSING, folder=scene_dir)
    out = scene_dir / "out"
    r = cli("run", scene, "--out", out)
    assert r.code == 2
    res = _results(out)
    assert res["executed_steps"] == ["glass_transition"]
    failed = {f["step"]: f["error"] for f in res["failed_steps"]}
    assert "no such file" in failed["read:gone"]
    assert "skipped" in failed["tg_of_missing"]
    # one status per step, written by the run and read back by the report
    assert res["status"] == {"read:tsweep": "executed", "glass_transition": "executed", "read:gone": "failed",
                             "tg_of_missing": "skipped"}
    assert "tg_tan_delta_C" in res["results"]["glass_transition"]
    assert (out / "report.html").exists()
    from labfric.report.view import view_of_results_json
    from labfric.registry import build_registry

    view = view_of_results_json(out / "results.json", build_registry(entry_points=False))
    assert {s.name: s.status for s in view.steps} == res["status"]
    assert {s.name: s.outcome for s in view.steps}["glass_transition"] == "ok"


@pytest.mark.parametrize("text, message", [
    ("[steps.x]\nanalysis = 'nope'\n", "no analysis named 'nope'"),
    ("[[inputs]]\nfile = 'a.txt'\n[steps.glass_transition]\ninputs = ['b']\n", "names input 'b'"),
    ("[steps.glass_transition]\nparams = { window = 'wide' }\n", "window"),
    ("[steps.glass_transition]\nparams = { nope = 1 }\n", "no parameter 'nope'"),
    ("[stepz]\n", "unknown section"),
    ("[steps.a\n", "not valid TOML"),
    ("[outputs]\nresults = ['missing']\n", "no step named 'missing'"),
])
def test_scene_errors_name_the_scene_file(cli, tmp_path, text, message):
    scene = tmp_path / "bad.toml"
    scene.write_text(text)
    r = cli("run", scene, "--out", tmp_path / "out")
    assert r.code == 2
    assert message in r.err and str(scene) in r.err and "Traceback" not in r.err


def test_store_round_trip(tmp_path, registry, samples):
    from labfric.analysis import Result
    from labfric.run.store import ResultStore

    ms = registry.read(samples / "ares_trios_text_sweeps.txt")
    store = ResultStore(tmp_path / "s.sqlite")
    store.put_measurements("k1", "read:x", "ares", "1", ms)
    back = store.get_measurements("k1")
    assert len(back) == len(ms)
    for a, b in zip(ms, back):
        assert a.kind == b.kind and a.metadata == b.metadata and a.header == b.header
        assert a.data.equals(b.data)
        assert a.provenance == b.provenance
    import pandas as pd

    r = Result(data={"x": 1.5, "names": ["a"]}, tables={"t": pd.DataFrame({"a": [1.0, 2.0], "b": ["u", "v"]})})
    store.put_result("k2", "s", "an", "1", r)
    got = store.get_result("k2")
    assert got.data == r.data and got.tables["t"].equals(r.tables["t"])
    assert store.get_result("nope") is None
    store.close()


def test_store_that_is_not_sqlite_is_an_input_error(tmp_path):
    from labfric.run.store import ResultStore

    bad = tmp_path / "store.sqlite"
    bad.write_text("this is not a database, it is a text file that someone named .sqlite\n" * 20)
    with pytest.raises(InputError, match="not a labfric SQLite store"):
        ResultStore(bad)


# --- wiring, exact keys, failures announced ------------------------------------------------------

TOY_PLUGIN = '''
from labfric import Analysis, Parameter, Result, hookimpl


def _value(inputs, params):
    return Result(data={"value": params["k"]})


def _alpha(inputs, params):
    # declares that it reads beta only: gamma is in the scene, but the plan does not give it
    return Result(data={"value": 10 * inputs.results["beta"].data["value"], "has_gamma": "gamma" in inputs.results})


def _omega(inputs, params):
    # declares nothing: it is given (and keyed on) both, though it reads only beta
    return Result(data={"value": 10 * inputs.results["beta"].data["value"], "has_gamma": "gamma" in inputs.results})


@hookimpl
def register_analyses():
    return [Analysis(name="beta", function=_value, parameters=(Parameter("k", 1.0),)),
            Analysis(name="gamma", function=_value, parameters=(Parameter("k", 1.0),)),
            Analysis(name="alpha", function=_alpha, uses=("beta", "gamma"), reads=("beta",)),
            Analysis(name="omega", function=_omega, uses=("beta", "gamma")),
            Analysis(name="cyc_a", function=_value, uses=("cyc_b",), parameters=(Parameter("k", 1.0),)),
            Analysis(name="cyc_b", function=_value, uses=("cyc_a",), parameters=(Parameter("k", 1.0),))]
'''


@pytest.fixture
def toy(tmp_path):
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "toy_steps.py").write_text(TOY_PLUGIN)
    return folder


def _toy_scene(tmp_path, body):
    path = tmp_path / "toy.toml"
    path.write_text(textwrap.dedent(body))
    return path


def test_a_key_holds_only_the_results_a_step_declares(cli, tmp_path, toy):
    scene = _toy_scene(tmp_path, """
        [steps.beta]
        params = { k = 2.0 }
        [steps.gamma]
        params = { k = 3.0 }
        [steps.alpha]
        [steps.omega]
    """)
    out = tmp_path / "out"
    r = cli("--plugins-dir", toy, "run", scene, "--out", out)
    assert r.code == 0, r.err
    res = _results(out)
    assert res["results"]["alpha"]["value"] == 20.0 and res["results"]["alpha"]["has_gamma"] is False
    assert res["results"]["alpha"]["_info"]["used_results"] == ["beta"]
    assert res["results"]["omega"]["has_gamma"] is True
    assert res["results"]["omega"]["_info"]["used_results"] == ["beta", "gamma"]
    # gamma changes: alpha is not given it, so alpha comes from the store; omega is, so it runs again
    scene.write_text(scene.read_text().replace("k = 3.0", "k = 4.0"))
    r = cli("--plugins-dir", toy, "run", scene, "--out", out)
    assert r.code == 0, r.err
    res = _results(out)
    assert res["executed_steps"] == ["gamma", "omega"] and set(res["cached_steps"]) == {"beta", "alpha"}
    # beta changes: both are given it, so both are computed again, with the new value
    scene.write_text(scene.read_text().replace("k = 2.0", "k = 5.0"))
    r = cli("--plugins-dir", toy, "run", scene, "--out", out)
    res = _results(out)
    assert res["executed_steps"] == ["beta", "alpha", "omega"] and res["results"]["alpha"]["value"] == 50.0
    # the plan knows every key before the run: all four are in the store
    r = cli("--plugins-dir", toy, "run", scene, "--out", out, "--plan")
    assert r.code == 0 and r.out.count("[cached]") == 4


def test_an_unknown_or_unused_result_slot_is_an_error(cli, tmp_path, toy):
    scene = _toy_scene(tmp_path, """
        [steps.beta]
        [steps.alpha]
        results = { betta = "beta" }
    """)
    r = cli("--plugins-dir", toy, "run", scene, "--out", tmp_path / "out")
    assert r.code == 2
    assert "'betta' is not a result any analysis provides" in r.err and "alpha takes beta, gamma" in r.err
    scene = _toy_scene(tmp_path, """
        [steps.gamma]
        [steps.beta]
        results = { gamma = "gamma" }
    """)
    r = cli("--plugins-dir", toy, "run", scene, "--out", tmp_path / "out")
    assert r.code == 2 and "'gamma' is a result analysis beta does not use" in r.err
    scene = _toy_scene(tmp_path, """
        [steps.beta]
        [steps.gamma]
        [steps.alpha]
        results = { beta = "gamma" }
    """)
    r = cli("--plugins-dir", toy, "run", scene, "--out", tmp_path / "out")
    assert r.code == 2 and "step 'gamma' provides 'gamma', not 'beta'" in r.err
    assert not (tmp_path / "out").exists()


def test_cycles_between_steps_are_detected(cli, tmp_path, toy):
    scene = _toy_scene(tmp_path, """
        [steps.cyc_a]
        [steps.cyc_b]
    """)
    r = cli("--plugins-dir", toy, "run", scene, "--out", tmp_path / "out")
    assert r.code == 2 and "cycle" in r.err and str(scene) in r.err


def test_failed_steps_are_announced_on_stderr(cli, scene_dir, write_scene):
    scene = write_scene(ONE_INPUT_MISSING, folder=scene_dir)
    r = cli("run", scene, "--out", scene_dir / "out")
    assert r.code == 2
    errors = [ln for ln in r.err.splitlines() if ln.startswith("labfric: error:")]
    assert len(errors) == 2
    assert "step read:gone failed" in errors[0] and "no such file" in errors[0]
    assert "step tg_of_missing failed" in errors[1] and "skipped" in errors[1]
    # outside a terminal: one line per finished step, with its time, and the report being written
    # (numbered in the order the steps finish, which on several processes need not be the plan's)
    finished = re.findall(r"^labfric: \[(\d)/4\] (\S+): (\w+) \(\d+\.\d s\)$", r.err, flags=re.M)
    assert sorted(int(n) for n, _, _ in finished) == [1, 2, 3, 4]
    assert ("glass_transition", "executed") in {(name, status) for _, name, status in finished}
    assert "writing report.html" in r.err
    # --plan flags the missing file as an error before anything runs
    r = cli("run", scene, "--out", scene_dir / "out2", "--plan")
    assert r.code == 2 and "[error: " in r.out and "no such file]" in r.out
    assert "labfric: error: step read:gone:" in r.err and "missing_export.txt" in r.err


def test_plan_flags_an_unknown_reader(cli, scene_dir):
    scene = scene_dir / "scene.toml"
    scene.write_text('[[inputs]]\nid = "t"\nfile = "ares_trios_text_sweeps.txt"\nreader = "nope"\n'
                     '[steps.glass_transition]\ninputs = ["t"]\n')
    r = cli("run", scene, "--plan")
    assert r.code == 2 and "no reader named 'nope'" in r.err


def test_progress_from_inside_a_step(tmp_path):
    """An analysis says how far it is through Inputs.say; outside a terminal each message is a line."""
    import io

    from labfric.run.progress import Progress

    stream = io.StringIO()
    bar = Progress(2, True, stream=stream)
    bar.step("hysteresis")
    bar.say("speed 1 of 4")
    bar.finished("hysteresis", "executed", 1.25)
    assert stream.getvalue().splitlines() == ["labfric: hysteresis: speed 1 of 4",
                                              "labfric: [1/2] hysteresis: executed (1.2 s)"]


def test_a_pool_with_an_idle_worker_calls_when_idle_in_this_process_while_steps_compute(scene_dir, registry, monkeypatch):
    """``execute_plans(when_idle=...)``: the two glass_transition steps depend only on one read, so
    after the read the 2-worker pool has one step in flight at some point with a worker free; the
    callable runs in this process (at least once, then every IDLE_POLL_S while a worker is free:
    the report's sections of finished steps are handed out from there), whatever the order; a
    serial run never calls it."""
    import os

    from labfric.run.execute import execute_plans
    from labfric.run.outcome import Outcome
    from labfric.run.plan import plan_scene
    from labfric.run.scene import read_scene_toml, scene_from_toml
    from labfric.run.store import ResultStore

    path = _write(scene_dir)
    scene = scene_from_toml(read_scene_toml(path), path)
    for jobs in (2, 1):
        calls = []
        plan = plan_scene(registry, scene, None)
        store = ResultStore(scene_dir / f"store{jobs}.sqlite")
        try:
            execute_plans(registry, store, [(plan, scene, Outcome(plan=plan, store_path=store.path))], jobs=jobs,
                          when_idle=lambda: calls.append(os.getpid()))
        finally:
            store.close()
        assert set(calls) == ({os.getpid()} if jobs > 1 else set())
