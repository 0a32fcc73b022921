"""The command line contract: read, plugins, analyze, errors (exit code 2, one line, no traceback)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import real_export

REAL = "ares_g2_trios_tts_frequency_sweeps.txt"  # a real export: in the shared reference folder only
LIMS = "ares_lims_frequency_sweeps.txt"  # the synthetic LIMS sample (same dialect)


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_read_json_on_the_real_export(cli):
    r = cli("read", real_export(REAL), "--json")
    assert r.code == 0, r.err
    items = r.json()
    assert len(items) == 20
    assert {i["reader"] for i in items} == {"ares"}
    assert {i["kind"] for i in items} == {"dma.frequency_sweep"}
    assert items[0]["columns"] == ["temperature_C", "frequency_Hz", "strain", "storage_modulus_Pa",
                                   "loss_modulus_Pa", "tan_delta"]
    assert items[0]["units"]["storage_modulus_Pa"] == "Pa"
    temps = [i["metadata"]["temperature_C"] for i in items]
    assert round(temps[0]) == 150 and round(temps[-1]) == -40
    assert all(i["n_rows"] == 17 for i in items)


def test_read_csv_stacks_the_steps(cli, tmp_path):
    out = tmp_path / "sweeps.csv"
    real = real_export(REAL)
    before = _digest(real)
    r = cli("read", real, "--csv", out)
    assert r.code == 0, r.err
    table = pd.read_csv(out)
    assert list(table.columns) == ["temperature_C", "frequency_Hz", "strain", "storage_modulus_Pa",
                                   "loss_modulus_Pa", "tan_delta"]
    assert len(table) == 20 * 17
    assert table["temperature_C"].max() == pytest.approx(150, abs=0.1)
    assert table["temperature_C"].min() == pytest.approx(-40, abs=0.1)
    assert table["storage_modulus_Pa"].iloc[0] == pytest.approx(10044.287109, rel=1e-9)
    assert _digest(real) == before  # input untouched


@pytest.mark.parametrize("name", ["ares_lims_frequency_sweeps.txt", "ares_trios_text_sweeps.txt",
                                  "ares_trios_csv_strain_sweeps.csv", "ares_orchestrator_frequency_sweeps.txt"])
def test_read_every_ares_sample(cli, samples, tmp_path, name):
    r = cli("read", samples / name, "--json")
    assert r.code == 0, r.err
    assert all(i["reader"] == "ares" for i in r.json())
    out = tmp_path / "x.csv"
    assert cli("read", samples / name, "--csv", out).code == 0
    assert np.isfinite(pd.read_csv(out)["storage_modulus_Pa"]).all()


def _bad_files(tmp_path, samples):
    real = (samples / LIMS).read_bytes()
    files = {
        "empty.txt": b"",
        "garbage.bin": bytes(range(256)) * 8,
        "text.txt": b"just some words\nnothing to see here\n",
        "truncated_header.txt": real[:real.index(b"[Step]")],  # cut before the first step
        "wrong_format.csv": b"a;b;c\nx;y;z\n",
        "broken_step.txt": b"[Step]\nStep name\tFrequency sweep (20 C)\nVariables\tFrequency\tStorage modulus\n"
                           b"Units\tHz\tPa\nData point\t1\t2\t3\t4\n",
    }
    paths = []
    for name, data in files.items():
        p = tmp_path / name
        p.write_bytes(data)
        paths.append(p)
    paths.append(tmp_path / "does_not_exist.txt")
    return paths


def test_bad_files_exit_2_with_one_line_naming_the_file(cli, samples, tmp_path):
    for path in _bad_files(tmp_path, samples):
        out = tmp_path / (path.name + ".out.csv")
        r = cli("read", path, "--json", "--csv", out)
        assert r.code == 2, (path.name, r.code, r.err)
        lines = r.err.strip().splitlines()
        errors = [ln for ln in lines if ln.startswith("labfric: error:")]
        assert len(errors) == 1, (path.name, r.err)
        assert str(path) in errors[0]
        assert "Traceback" not in r.err
        assert not out.exists()


def test_unknown_reader_and_bad_option_are_usage_errors(cli, samples):
    r = cli("read", samples / LIMS, "--reader", "nope")
    assert r.code == 2 and "no reader named 'nope'" in r.err
    r = cli("read", samples / LIMS, "--option", "novalue")
    assert r.code == 2 and "KEY=VALUE" in r.err
    r = cli("read", samples / LIMS, "--option", "colour=blue")
    assert r.code == 2 and "no option colour" in r.err


def test_csv_output_never_overwrites_the_input(cli, samples, tmp_path):
    copy = tmp_path / "in.txt"
    copy.write_bytes((samples / "ares_lims_frequency_sweeps.txt").read_bytes())
    before = _digest(copy)
    r = cli("read", copy, "--csv", copy)
    assert r.code == 2 and "never written" in r.err
    assert _digest(copy) == before


def test_plugins_json_lists_builtins_with_origin(cli):
    r = cli("plugins", "--json")
    assert r.code == 0
    entries = r.json()
    ares = next(e for e in entries if e["name"] == "ares")
    assert ares["type"] == "reader" and ares["origin"] == "built-in"
    assert "dma.frequency_sweep" in ares["kinds"]
    tg = next(e for e in entries if e["name"] == "glass_transition")
    assert tg["type"] == "analysis" and tg["origin"] == "built-in"
    assert set(entries[0]) >= {"name", "type", "kinds", "origin"}


def test_analyze_json_and_out(cli, samples, tmp_path):
    r = cli("analyze", "glass_transition", samples / "ares_trios_text_sweeps.txt", "--json",
            "--out", tmp_path / "tg")
    assert r.code == 0, r.err
    result = r.json()
    assert -30 < result["tg_tan_delta_C"] < 10
    assert (tmp_path / "tg" / "result.json").exists()
    assert (tmp_path / "tg" / "peaks.csv").exists()
    assert (tmp_path / "tg" / "tan_delta_peak.svg").read_text().startswith("<svg")
    assert json.loads((tmp_path / "tg" / "result.json").read_text())["_info"]["analysis"] == "glass_transition"


def test_analyze_errors(cli, samples):
    r = cli("analyze", "no_such_analysis")
    assert r.code == 2 and "no analysis named" in r.err
    r = cli("analyze", "glass_transition", samples / "ares_lims_frequency_sweeps.txt")
    assert r.code == 2 and "takes dma.temperature_sweep" in r.err
    r = cli("analyze", "glass_transition", samples / "ares_trios_text_sweeps.txt", "--param", "window=x")
    assert r.code == 2 and "window" in r.err
    r = cli("analyze", "glass_transition", samples / "ares_trios_text_sweeps.txt", "--param", "speed=1")
    assert r.code == 2 and "no parameter 'speed'" in r.err


def test_internal_errors_exit_1_without_traceback(cli, monkeypatch, samples):
    import labfric.cli as cli_module

    def boom(args):
        raise ZeroDivisionError("deliberate")

    monkeypatch.setitem(cli_module.COMMANDS, "plugins", boom)
    r = cli("plugins")
    assert r.code == 1
    assert "internal error: ZeroDivisionError: deliberate" in r.err and "Traceback" not in r.err


def test_analyze_text_prints_the_headline_numbers(cli, samples):
    path = samples / "ares_trios_text_sweeps.txt"
    r = cli("analyze", "glass_transition", path)
    assert r.code == 0, r.err
    js = cli("analyze", "glass_transition", path, "--json").json()
    tg = js["tg_tan_delta_C"]
    assert -30 < tg < 10  # the generator's Tg of the sample (tan delta peak near -13 degC)
    line = next(ln for ln in r.out.splitlines() if "Tg (tan δ peak)" in ln)
    shown = float(line.split(":")[1].split()[0])
    assert shown == pytest.approx(tg, abs=0.006) and "°C" in line
    assert "list of" not in r.out and "table of" not in r.out


def test_analyze_text_lists_values_per_speed(cli, samples):
    r = cli("analyze", "friction_curve", samples / "tribometer_de_untitled.lvm")
    assert r.code == 0, r.err
    js = cli("analyze", "friction_curve", samples / "tribometer_de_untitled.lvm", "--json").json()
    line = next(ln for ln in r.out.splitlines() if "measured µ" in ln)
    for point in js["summary"]:
        assert f"({point['speed_m_s']:.3g} m/s)" in line
    values = [float(v.split(" ±")[0]) for v in line.split(": ", 1)[1].split("), ")]
    assert values == pytest.approx([p["mu"] for p in js["summary"]], abs=6e-4)


def test_read_csv_keeps_kinds_apart(cli, samples, tmp_path):
    # the older TRIOS text export holds a temperature sweep and a strain sweep
    out = tmp_path / "both.csv"
    r = cli("read", samples / "ares_trios_text_sweeps.txt", "--csv", out)
    assert r.code == 0, r.err
    kinds = {m["kind"] for m in cli("read", samples / "ares_trios_text_sweeps.txt", "--json").json()}
    table = pd.read_csv(out)
    if len(kinds) > 1:
        assert list(table.columns[-2:]) == ["measurement", "kind"]
        assert set(table["kind"]) == kinds
        n_rows = [m["n_rows"] for m in cli("read", samples / "ares_trios_text_sweeps.txt", "--json").json()]
        assert table.groupby("measurement").size().tolist() == n_rows


@pytest.mark.parametrize("case", ["under_a_file", "out_is_a_file", "results_json_is_a_folder"])
def test_output_errors_exit_2_before_computing(cli, samples, tmp_path, case):
    scene = tmp_path / "scene.toml"
    (tmp_path / "t.txt").write_bytes((samples / "ares_trios_text_sweeps.txt").read_bytes())
    scene.write_text('[[inputs]]\nid = "t"\nfile = "t.txt"\n[steps.glass_transition]\ninputs = ["t"]\n')
    blocker = tmp_path / "plain_file"
    blocker.write_text("x")
    if case == "under_a_file":
        out = blocker / "sub" / "out"
    elif case == "out_is_a_file":
        out = blocker
    else:
        out = tmp_path / "out"
        (out / "results.json").mkdir(parents=True)
    r = cli("run", scene, "--out", out)
    assert r.code == 2, r.err
    errors = [ln for ln in r.err.splitlines() if ln.startswith("labfric: error:")]
    assert len(errors) == 1 and "--out" in errors[0] and "Traceback" not in r.err
    assert not list(tmp_path.rglob("labfric-store.sqlite"))  # nothing was computed or stored
    r = cli("analyze", "glass_transition", tmp_path / "t.txt", "--out", out if case != "results_json_is_a_folder"
            else blocker)
    assert r.code == 2 and "--out" in r.err


def test_output_that_cannot_be_written(cli, samples, tmp_path):
    import os

    target = Path("/proc/labfric-out") if Path("/proc/self").exists() else None
    if target is None:
        pytest.skip("no /proc to stand for a read-only place")
    r = cli("analyze", "glass_transition", samples / "ares_trios_text_sweeps.txt", "--out", target)
    assert r.code == 2 and "cannot write there" in r.err and "Traceback" not in r.err
    if os.geteuid() != 0:  # root writes into a read-only folder anyway; only /proc stands for it then
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        try:
            r = cli("analyze", "glass_transition", samples / "ares_trios_text_sweeps.txt", "--out", ro / "x")
            assert r.code == 2 and "cannot write there" in r.err
        finally:
            ro.chmod(0o755)


def test_read_csv_into_a_missing_folder(cli, samples, tmp_path):
    out = tmp_path / "missing" / "x.csv"
    r = cli("read", samples / "ares_lims_frequency_sweeps.txt", "--csv", out)
    assert r.code == 2 and "does not exist" in r.err and str(out.parent) in r.err
    assert not out.parent.exists()  # no folder made that was not asked for


def _abaqus_blocks(text):
    """An independent reader of Abaqus keyword lines: {keyword: (options, [rows of floats])}."""
    blocks, current = {}, None
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            head, *opts = [p.strip() for p in line[1:].split(",")]
            current = ({o.split("=")[0].strip(): (o.split("=")[1].strip() if "=" in o else True) for o in opts}, [])
            blocks[head.upper()] = current
        else:
            current[1].append([float(x) for x in line.split(",")])
    return blocks


def test_export_abaqus_card_reads_back(cli, tmp_path):
    # the fits of a run, written by hand (so the test does not depend on a long scene run)
    results = {"plan": ["hyperelastic", "prony"], "executed_steps": [], "scene": {"material": {"name": "H-CB40"}},
               "results": {
                   "hyperelastic": {"model": "yeoh", "C10_Pa": 579736.6277776598, "C20_Pa": -53687.396464481426,
                                    "C30_Pa": 173436.44307565995, "_info": {"analysis": "hyperelastic"}},
                   "prony": {"G0_Pa": 113451430.4, "g_inf": 0.0105808, "terms": [
                       {"g": 0.5, "tau_s": 2.887147022011574e-11}, {"g": 0.3, "tau_s": 1e-3},
                       {"g": 0.1894192, "tau_s": 9496.429429951424}], "_info": {"analysis": "prony"}}}}
    src = tmp_path / "results.json"
    src.write_text(json.dumps(results))
    out = tmp_path / "card.inp"
    r = cli("export", "abaqus", src, "--out", out)
    assert r.code == 0, r.err
    blocks = _abaqus_blocks(out.read_text())
    assert blocks["MATERIAL"][0]["NAME"] == "H-CB40"
    opts, rows = blocks["HYPERELASTIC"]
    assert "YEOH" in opts and opts["MODULI"] == "LONG TERM"
    assert rows == [pytest.approx([579736.6277776598, -53687.396464481426, 173436.44307565995, 0, 0, 0], rel=1e-9)]
    opts, rows = blocks["VISCOELASTIC"]
    assert opts["TIME"] == "PRONY"
    assert rows == [pytest.approx([t["g"], 0.0, t["tau_s"]], rel=1e-9) for t in results["results"]["prony"]["terms"]]
    # printed when no --out is given
    r = cli("export", "abaqus", src)
    assert r.code == 0 and "*VISCOELASTIC, TIME=PRONY" in r.out


def test_export_abaqus_errors(cli, tmp_path):
    src = tmp_path / "results.json"
    src.write_text(json.dumps({"plan": [], "results": {"glass_transition": {"tg_tan_delta_C": -13.0}}}))
    r = cli("export", "abaqus", src)
    assert r.code == 2 and "neither a Yeoh" in r.err
    r = cli("export", "abaqus", tmp_path / "nope.json")
    assert r.code == 2 and "no such results file" in r.err


WARNING_PLUGIN = '''\
from labfric import hookimpl
from labfric.analysis import Analysis, Result


def _doubtful(inputs, params):
    return Result(data={"x": 1.0}, warnings=["the fit reached its iteration limit (200)"])


@hookimpl
def register_analyses():
    return [Analysis(name="doubtful", function=_doubtful)]
'''


@pytest.mark.parametrize("mode", [[], ["--json"]])
def test_analyze_prints_every_warning_on_stderr_as_run_does(cli, tmp_path, mode):
    """Not only the plausibility ones: a script that pipes stdout still sees a step's doubt."""
    (tmp_path / "warns.py").write_text(WARNING_PLUGIN, encoding="utf-8")
    r = cli("--plugins-dir", str(tmp_path), "analyze", "doubtful", *mode)
    assert r.code == 0, r.err
    assert "labfric: warning: the fit reached its iteration limit (200)" in r.err
