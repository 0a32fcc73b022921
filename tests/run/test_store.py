"""The results store detects its own damage (checksums on every row and array file), recomputes
what is damaged after one warning, replaces a damaged database, and takes concurrent writers."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from labfric.analysis import Result
from labfric.errors import InputError
from labfric.run.store import ResultStore

REPO = Path(__file__).resolve().parents[2]


def _result(c1: float = 4.91) -> Result:
    table = pd.DataFrame({"temperature_C": [0.0, 20.0, 40.0], "log10_aT": [2.5, 0.0, -1.75],
                          "name": ["a", "b", "c"]})
    return Result(data={"wlf": {"C1": c1, "C2": 120.5}}, tables={"shifts": table}, warnings=[], info={})


def _store_with_result(tmp_path, key="k" * 64, c1=4.91):
    store = ResultStore(tmp_path / "s.sqlite")
    store.put_result(key, "mastering", "mastering", "1", _result(c1))
    return store, key


def _array_files(store: ResultStore) -> list[Path]:
    return sorted(p for p in store.blobs.rglob("*") if p.is_file())


def _read_warned(fn):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = fn()
    return out, [str(w.message) for w in caught]


def test_round_trip_of_measurements_and_results(tmp_path, registry, samples):
    ms = registry.read(samples / "ares_trios_text_sweeps.txt")
    store = ResultStore(tmp_path / "s.sqlite")
    store.put_measurements("m" * 64, "read:x", "ares", "1", ms)
    store.put_result("r" * 64, "s", "an", "1", _result())
    back, warned = _read_warned(lambda: store.get_measurements("m" * 64))
    assert not warned and len(back) == len(ms)
    for a, b in zip(ms, back):
        assert a.data.equals(b.data) and a.metadata == b.metadata
    got = store.get_result("r" * 64)
    assert got.data == {"wlf": {"C1": 4.91, "C2": 120.5}}
    assert got.tables["shifts"]["log10_aT"].tolist() == [2.5, 0.0, -1.75]
    store.close()


@pytest.mark.parametrize("damage", ["flip", "truncate", "delete"])
def test_damaged_array_file_is_reported_once_and_recomputed(tmp_path, damage):
    store, key = _store_with_result(tmp_path)
    (path,) = _array_files(store)
    data = bytearray(path.read_bytes())
    if damage == "flip":
        data[len(data) // 2] ^= 0x01
        path.write_bytes(bytes(data))
    elif damage == "truncate":
        path.write_bytes(bytes(data[: len(data) // 3]))
    else:
        path.unlink()
    got, warned = _read_warned(lambda: store.get_result(key))
    assert got is None
    assert len(warned) == 1 and "step mastering" in warned[0] and "recomputing" in warned[0]
    # once: the damaged entry is gone, the next read is a plain miss
    again, warned_again = _read_warned(lambda: store.get_result(key))
    assert again is None and not warned_again
    store.put_result(key, "mastering", "mastering", "1", _result())
    assert store.get_result(key).data["wlf"]["C1"] == 4.91
    store.close()


def test_changed_digit_in_the_database_is_detected(tmp_path):
    store, key = _store_with_result(tmp_path)
    store.close()
    db = sqlite3.connect(tmp_path / "s.sqlite")
    (payload,) = db.execute("SELECT payload FROM entries WHERE key = ?", (key,)).fetchone()
    assert '"C1": 4.91' in payload
    with db:
        db.execute("UPDATE entries SET payload = ? WHERE key = ?", (payload.replace('"C1": 4.91', '"C1": 4.97'), key))
    db.close()
    store = ResultStore(tmp_path / "s.sqlite")
    got, warned = _read_warned(lambda: store.get_result(key))
    assert got is None and len(warned) == 1 and "checksum" in warned[0]
    assert not store.has(key)
    store.close()


def test_byte_flips_anywhere_in_the_database_never_give_a_wrong_entry(tmp_path):
    """Every flip either leaves the entries intact, or is caught (a miss, a warning), never an
    exception and never a changed value."""
    src, key = _store_with_result(tmp_path / "src")
    keys = [key] + [f"{i:064d}" for i in range(1, 6)]
    for i, k in enumerate(keys[1:], start=1):
        src.put_result(k, f"step{i}", "an", "1", _result(1.0 + i))
    src.close()
    good = (tmp_path / "src" / "s.sqlite").read_bytes()
    expected = {k: (4.91 if k == key else 1.0 + i) for i, k in enumerate(keys)}
    rng = np.random.default_rng(14)
    positions = sorted(set(rng.integers(0, len(good), 60).tolist()) | {0, 5, 17, 100, len(good) - 1})
    caught = 0
    for n, pos in enumerate(positions):
        folder = tmp_path / f"f{n}"
        folder.mkdir()
        (folder / "s.sqlite.d").symlink_to(tmp_path / "src" / "s.sqlite.d")
        damaged = bytearray(good)
        damaged[pos] ^= 0x5A
        (folder / "s.sqlite").write_bytes(bytes(damaged))
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            store = ResultStore(folder / "s.sqlite")
            for k in keys:
                got = store.get_result(k)
                assert got is None or got.data["wlf"]["C1"] == expected[k], (pos, k)
            store.put_result("z" * 64, "new", "an", "1", _result(7.5))  # still writable
            assert store.get_result("z" * 64).data["wlf"]["C1"] == 7.5
            store.close()
        caught += bool(w)
    assert caught >= 1


def test_unreadable_database_is_moved_aside_and_replaced(tmp_path):
    store, key = _store_with_result(tmp_path)
    store.close()
    path = tmp_path / "s.sqlite"
    data = bytearray(path.read_bytes())
    data[0:16] = b"garbage garbage!"  # the header itself: 'file is not a database'
    path.write_bytes(bytes(data))
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        fresh = ResultStore(path)
    assert len(w) == 1 and "damaged" in str(w[0].message) and "fresh store" in str(w[0].message)
    assert fresh.get_result(key) is None
    fresh.put_result(key, "mastering", "mastering", "1", _result())
    assert fresh.get_result(key).data["wlf"]["C1"] == 4.91
    fresh.close()
    assert len(list(tmp_path.glob("s.sqlite.damaged-*"))) == 1


def test_a_file_that_is_no_store_is_refused_not_replaced(tmp_path):
    bad = tmp_path / "notes.sqlite"
    bad.write_text("not a database\n" * 50)
    with pytest.raises(InputError, match="not a labfric SQLite store"):
        ResultStore(bad)
    assert bad.read_text() == "not a database\n" * 50


_WRITER = textwrap.dedent("""
    import sys, warnings
    import pandas as pd
    from labfric.analysis import Result
    from labfric.run.store import ResultStore
    path, me = sys.argv[1], int(sys.argv[2])
    for i in range(30):
        store = ResultStore(path)
        key = f"{i % 5:064d}"  # both writers write the same five keys, over and over
        table = pd.DataFrame({"x": [float(i % 5)] * 200})
        store.put_result(key, f"step{i % 5}", "an", "1", Result(data={"v": i % 5}, tables={"t": table}))
        got = store.get_result(key)
        assert got is not None and got.data["v"] == i % 5 and (got.tables["t"]["x"] == i % 5).all(), i
        store.close()
    print("ok", me)
""")


def test_two_processes_writing_one_store(tmp_path):
    path = tmp_path / "shared.sqlite"
    procs = [subprocess.Popen([sys.executable, "-c", _WRITER, str(path), str(me)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for me in (1, 2)]
    outs = [p.communicate(timeout=240) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
        assert out.startswith("ok")
    store = ResultStore(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no damage may be found
        for i in range(5):
            assert store.get_result(f"{i:064d}").data["v"] == i
    store.close()


#: one glass_transition step on the sample temperature sweep
TG_SCENE = """
    [scene]
    name = "{name_}"
    [[inputs]]
    id = "dma"
    file = "{samples}/ares_trios_text_sweeps.txt"
    [steps.glass_transition]
    inputs = ["dma"]
    [outputs]
    results = ["glass_transition"]
"""


def test_two_scene_runs_on_one_out_folder(tmp_path, write_scene):
    scene = write_scene(TG_SCENE, name_="concurrent")
    out = tmp_path / "out"
    exe = [sys.executable, "-m", "labfric.cli"] if not (Path(sys.executable).parent / "labfric").exists() \
        else [str(Path(sys.executable).parent / "labfric")]
    for trial in range(2):
        procs = [subprocess.Popen(exe + ["run", str(scene), "--out", str(out)], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True) for _ in range(2)]
        for p in procs:
            _, err = p.communicate(timeout=240)
            assert p.returncode == 0, (trial, err)
            assert "Traceback" not in err and "damaged" not in err
    results = json.loads((out / "results.json").read_text())
    assert results["cached_steps"] == ["glass_transition"]




def test_damaged_entry_in_a_scene_run_recomputes_to_the_same_result(tmp_path, cli, write_scene):
    scene = write_scene(TG_SCENE, name_="damage")
    out = tmp_path / "out"
    first = cli("run", scene, "--out", out)
    assert first.code == 0
    def numbers(doc):  # wall times differ between runs; everything else must not
        return {k: {f: v for f, v in r.items() if f != "_info"} for k, r in doc["results"].items()}

    before = numbers(json.loads((out / "results.json").read_text()))
    for path in (out / "labfric-store.sqlite.d").rglob("*.np*"):
        data = bytearray(path.read_bytes())
        data[len(data) // 2] ^= 0xFF
        path.write_bytes(bytes(data))
    second = cli("run", scene, "--out", out)
    assert second.code == 0 and "Traceback" not in second.err
    assert second.err.count("recomputing it") >= 1
    after = json.loads((out / "results.json").read_text())
    assert numbers(after) == before and after["executed_steps"] == ["glass_transition"]
    third = cli("run", scene, "--out", out)
    assert third.code == 0 and "recomputing" not in third.err
    assert json.loads((out / "results.json").read_text())["cached_steps"] == ["glass_transition"]


def test_a_damaged_database_in_a_scene_run_is_replaced_with_a_warning(tmp_path, cli, write_scene):
    scene = write_scene(TG_SCENE, name_="damaged database")
    out = tmp_path / "out"
    assert cli("run", scene, "--out", out).code == 0
    tg = json.loads((out / "results.json").read_text())["results"]["glass_transition"]["tg_tan_delta_C"]
    db = out / "labfric-store.sqlite"
    data = bytearray(db.read_bytes())
    data[:16] = bytes(16)
    db.write_bytes(bytes(data))
    again = cli("run", scene, "--out", out)
    assert again.code == 0 and "Traceback" not in again.err
    assert "is damaged" in again.err and "fresh store" in again.err
    after = json.loads((out / "results.json").read_text())
    assert after["executed_steps"] == ["glass_transition"]
    assert after["results"]["glass_transition"]["tg_tan_delta_C"] == tg
