"""The command line contract: read, plugins, analyze, errors (exit code 2, one line, no traceback)."""

from __future__ import annotations

import hashlib
import json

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
