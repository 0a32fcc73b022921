"""The cache-key rules (labfric/run/keys.py) against keys made by hand from their documented
recipe, and what the plan gives each step: declared reads, collected partners, unused inputs."""

from __future__ import annotations

import hashlib
import json
import shutil
import textwrap
import warnings

import pytest

from labfric.run.keys import analysis_key, make_key, read_key


def _sha(parts) -> str:
    # the documented recipe: sha256 of the canonical JSON (sorted keys, no spaces) of the parts
    return hashlib.sha256(json.dumps(parts, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def test_keys_follow_their_documented_recipe():
    assert make_key("a", {"b": 1, "a": [1.5, None]}) == _sha(["a", {"a": [1.5, None], "b": 1}])
    # a read: content hash, reader, version, options, dependency hashes; a condition only when given
    assert read_key("f" * 64, "ares", "3", {"x": "1"}, []) == _sha(["read", "f" * 64, "ares", "3", {"x": "1"}, []])
    assert read_key("f" * 64, "ares", "3", {}, ["d"], "water") == \
        _sha(["read", "f" * 64, "ares", "3", {}, ["d"], {"condition": "water"}])
    # an analysis: its base and the keys of what it is given, whatever order they come in
    assert analysis_key("base", {"b": "kb", "a": "ka"}) == _sha(["analysis-exact", "base", {"a": "ka", "b": "kb"}])


TOY = '''
from labfric import Analysis, Parameter, Result, hookimpl


def _value(inputs, params):
    return Result(data={"value": params["k"]})


def _pick(inputs, params):
    return Result(data={"value": inputs.results[params["source"]].data["value"], "given": sorted(inputs.results)})


@hookimpl
def register_analyses():
    return [Analysis(name="beta", function=_value, parameters=(Parameter("k", 1.0),)),
            Analysis(name="gamma", function=_value, parameters=(Parameter("k", 1.0),)),
            Analysis(name="table", function=_value, parameters=(Parameter("k", 1.0), Parameter("table", None, type="path"))),
            # reads the one result its parameter names
            Analysis(name="pick", function=_pick, uses=("beta", "gamma"), reads=lambda p: (p["source"],),
                     parameters=(Parameter("source", "beta", type="str", choices=("beta", "gamma")),))]
'''


@pytest.fixture
def toy_registry(tmp_path):
    from labfric.registry import build_registry

    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "toy_keys.py").write_text(TOY)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_registry(plugins_dirs=[str(tmp_path / "plugins")])


def _plan(reg, path, body):
    from labfric.run.plan import plan_scene
    from labfric.run.scene import load_scene

    path.write_text(textwrap.dedent(body))
    return plan_scene(reg, load_scene(path))


def test_a_step_is_given_and_keyed_on_the_results_it_declares(toy_registry, tmp_path):
    scene = tmp_path / "toy.toml"
    body = """
        [steps.beta]
        params = {{ k = 2.0 }}
        [steps.gamma]
        params = {{ k = {gamma} }}
        [steps.pick]
        params = {{ source = "{source}" }}
    """
    first = _plan(toy_registry, scene, body.format(gamma=3.0, source="beta")).by_name("pick")
    assert first.upstream == {"beta": "beta"}  # gamma is in the scene, but pick does not read it
    # gamma changes: pick's key does not
    assert _plan(toy_registry, scene, body.format(gamma=4.0, source="beta")).by_name("pick").key == first.key
    # pick now reads gamma: given gamma only, and keyed on it
    other = _plan(toy_registry, scene, body.format(gamma=4.0, source="gamma"))
    assert other.by_name("pick").upstream == {"gamma": "gamma"}
    assert other.by_name("pick").key == analysis_key(other.by_name("pick").base_key,
                                                     {"gamma": other.by_name("gamma").key})


def test_a_file_parameter_is_keyed_on_its_content_and_name_not_on_where_the_scene_folder_lies(toy_registry, tmp_path):
    """A scene folder copied elsewhere (to a colleague, to an archive) keeps its keys, so its results
    are found in a shared store; editing the file's content changes the key."""
    body = """
        [steps.t]
        analysis = "table"
        params = { table = "liquids.csv" }
        """

    def key_in(folder, content):
        folder.mkdir(exist_ok=True)
        (folder / "liquids.csv").write_text(content)
        plan = _plan(toy_registry, folder / "scene.toml", body)
        step = next(s for s in plan.steps if s.name == "t")
        assert step.params["table"] == str(folder / "liquids.csv")  # the analysis gets the resolved path
        return step.key

    here = key_in(tmp_path / "here", "water,72.8\n")
    assert key_in(tmp_path / "copied", "water,72.8\n") == here
    assert key_in(tmp_path / "edited", "water,72.9\n") != here


def test_the_run_gives_an_analysis_only_what_it_declares(toy_registry, tmp_path):
    from labfric.run.runner import run_scene

    scene = tmp_path / "toy.toml"
    scene.write_text('[steps.beta]\nparams = { k = 2.0 }\n[steps.gamma]\nparams = { k = 3.0 }\n'
                     '[steps.pick]\nparams = { source = "gamma" }\n')
    outcome = run_scene(toy_registry, scene, out=str(tmp_path / "out"), report=False, progress=False, jobs=1)
    assert outcome.results["pick"].data == {"value": 3.0, "given": ["gamma"]}
    assert outcome.results_json["status"] == {"beta": "executed", "gamma": "executed", "pick": "executed"}


@pytest.fixture(scope="module")
def sample_copy(tmp_path_factory, samples):
    folder = tmp_path_factory.mktemp("sample")
    shutil.copytree(samples, folder, dirs_exist_ok=True)
    return folder


def _keys(registry, scene_path) -> dict[str, str]:
    from labfric.run.plan import plan_scene
    from labfric.run.scene import load_scene

    return {s.name: s.key for s in plan_scene(registry, load_scene(scene_path)).steps}


def test_a_prediction_is_keyed_on_its_own_substrate_only(registry, sample_copy):
    """Editing the granite water run changes the granite steps' keys; every multi-indenter step,
    its prediction included, keeps its key, so a rerun takes it from the store."""
    from labfric.run.plan import plan_scene
    from labfric.run.scene import load_scene

    scene = sample_copy / "scene.toml"
    plan = plan_scene(registry, load_scene(scene))
    prediction = plan.by_name("prediction_mi")
    assert sorted(prediction.upstream) == ["adhesion@adhesion_mi", "hysteresis", "mastering", "wet_adhesion@wet_mi_soap",
                                           "wet_adhesion@wet_mi_water", "wet_adhesion@wet_mi_water_soap"]
    before = {s.name: s.key for s in plan.steps}
    run = sample_copy / "tribometer_granite_water.csv"
    text = run.read_text(encoding="utf-8")
    run.write_text(text.replace("nominal pressure,260000 Pa", "nominal pressure,260000 Pa\noperator,someone else", 1),
                   encoding="utf-8")
    try:
        after = _keys(registry, scene)
    finally:
        run.write_text(text, encoding="utf-8")
    changed = {name for name in before if before[name] != after[name]}
    assert changed == {"read:tribo_granite_water", "friction_granite_water", "wet_granite_water",
                       "prediction_granite"}


def test_inputs_no_requested_output_needs_are_not_read(registry, sample_copy, cli):
    scene = sample_copy / "only_mastering.toml"
    text = (sample_copy / "scene.toml").read_text(encoding="utf-8")
    # an unrelated input whose file is missing, and outputs that need only the master curve
    text = text.replace("[[inputs]]", '[[inputs]]\nid = "lost"\nfile = "no_such_export.csv"\n\n[[inputs]]', 1)
    scene.write_text(text + '\n[outputs]\nresults = ["mastering"]\n', encoding="utf-8")
    r = cli("run", scene, "--plan")
    assert r.code == 0, r.err
    planned = [line.split()[1] for line in r.out.splitlines() if line[:3].strip().rstrip(".").isdigit()]
    assert planned == ["read:dma_frequency", "mastering"]
    assert "unused input lost: no requested step takes it (and the file is missing); not read" in r.out
    assert "unused input granite: no requested step takes it; not read" in r.out


def test_editing_the_granite_profile_leaves_the_multi_indenter_chain_cached(registry, sample_copy):
    """The multi-indenter's solver, dewetting and prediction steps take nothing built on the granite
    profile (hysteresis reads profile_scales only with band=, dewetting the roughness only where
    its step names it), so editing that profile changes none of their keys."""
    from labfric.run.plan import plan_scene
    from labfric.run.scene import load_scene

    scene = sample_copy / "scene.toml"
    plan = plan_scene(registry, load_scene(scene))
    before = {s.name: s.key for s in plan.steps}
    profile = sample_copy / "profilometer_gwyddion.txt"
    text = profile.read_text(encoding="utf-8")
    profile.write_text(text.replace("-2.803392e-04", "-2.803393e-04", 1), encoding="utf-8")
    try:
        after = _keys(registry, scene)
    finally:
        profile.write_text(text, encoding="utf-8")
    changed = {name for name in before if before[name] != after[name]}
    assert "read:granite" in changed and "hysteresis_granite" in changed and "dewetting_granite" in changed
    for name in ("hysteresis", "static_indentation", "dewetting", "adhesion_mi", "wet_mi_water", "prediction_mi",
                 "heat_mi"):
        assert name in before and name not in changed, name
