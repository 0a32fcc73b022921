"""Reading speed and memory of the tribometer reader on large LabVIEW files.

Writes German-locale ``.lvm`` files (decimal comma, ``Untitled N`` channels, a sparse ``Comment``
column, the usual layout of the tribometer program) of about 1, 10 and 100 MB into a temporary
folder, reads each with ``TribometerReader`` and reports the wall time (best of a few runs for
the small files) and the memory one read needs: the growth of the peak resident memory of a fresh
process while it reads the file once (Linux ``VmHWM``, reset just before the read;
``tracemalloc`` does not see the buffers pandas' C parser allocates), next to the size of what the reader returns. A 10 MB file
cut into 2000 segments (LabVIEW's Write To Measurement File called in a loop writes one segment
header per call) shows the cost of segments; a plain per-line Python parser on the 1 MB file
is the baseline the C parser replaces. ``run(quick=True)`` does only the 1 and 10 MB files of one segment, each read once.
"""

from __future__ import annotations

import gc
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from labfric.bench import Table

CHANNELS = "time:X_Value,position:Untitled 1,normal_force:Untitled 2,friction_force:Untitled 3"
_ROW_BYTES = 44  # about, for the format below


def _header(samples: int, rate: float) -> str:
    return ("LabVIEW Measurement\t\nWriter_Version\t2\nReader_Version\t2\nSeparator\tTab\n"
            "Decimal_Separator\t,\nMulti_Headings\tYes\nX_Columns\tOne\nTime_Pref\tRelative\n"
            "Operator\tbench\nDate\t2019/03/12\nTime\t10:15:02,512\n***End_of_Header***\t\n\n")


def _segment_header(samples: int, rate: float, t0: float) -> str:
    dx = f"{1.0 / rate:.6f}".replace(".", ",")
    x0 = f"{t0:.16E}".replace(".", ",")
    return (f"Channels\t4\t\t\t\t\nSamples\t{samples}\t{samples}\t{samples}\t{samples}\t\n"
            "Date\t2019/03/12\t2019/03/12\t2019/03/12\t2019/03/12\t\n"
            "Time\t10:15:02,512\t10:15:02,512\t10:15:02,512\t10:15:02,512\t\n"
            "Y_Unit_Label\t°C\tmm\tN\tN\t\nX_Dimension\tTime\tTime\tTime\tTime\t\n"
            f"X0\t{x0}\t{x0}\t{x0}\t{x0}\t\nDelta_X\t{dx}\t{dx}\t{dx}\t{dx}\t\n"
            "***End_of_Header***\t\t\t\t\t\t\nX_Value\tUntitled\tUntitled 1\tUntitled 2\tUntitled 3\tComment\n")


def _rows(start: int, n: int, rate: float, rng: np.random.Generator) -> str:
    """Rows ``start .. start+n`` of a run of back-and-forth strokes at 10 mm/s over 20 mm."""
    i = np.arange(start, start + n)
    t = i / rate
    period = 4.0  # s: 2 s forward, 2 s back
    phase = np.mod(t, period)
    x = np.where(phase < 2.0, 10.0 * phase, 40.0 - 10.0 * phase)  # mm
    direction = np.where(phase < 2.0, 1.0, -1.0)
    frame = pd.DataFrame({
        "t": t, "T": 20.0 + 0.02 * rng.standard_normal(n), "x": x + 5e-4 * rng.standard_normal(n),
        "fn": 60.0 + 0.15 * rng.standard_normal(n),
        "ff": 0.8 + direction * 72.0 * (1 + 0.01 * rng.standard_normal(n)),
    })
    text = frame.to_csv(sep="\t", header=False, index=False, float_format="%.4f", decimal=",",
                        lineterminator="\n")
    # a comment at each stroke start, as the program writes it (sparse, most rows have none)
    return text


def write_lvm(path: Path, target_bytes: int, segments: int = 1, rate: float = 1000.0,
              seed: int = 1) -> int:
    """Write a tribometer-like ``.lvm`` of about ``target_bytes``; returns the number of rows."""
    rng = np.random.default_rng(seed)
    n_rows = max(10, target_bytes // _ROW_BYTES)
    per_segment = int(np.ceil(n_rows / segments))
    written = 0
    with open(path, "w", encoding="cp1252", newline="") as fh:
        fh.write(_header(n_rows, rate))
        for k in range(segments):
            n_seg = min(per_segment, n_rows - written)
            if n_seg <= 0:
                break
            # Samples is left as the program planned it, not as written: the reader counts rows
            fh.write(_segment_header(per_segment, rate, written / rate))
            first = True
            for start in range(written, written + n_seg, 200_000):
                n = min(200_000, written + n_seg - start)
                text = _rows(start, n, rate, rng)
                if first:  # the first row of a segment carries the program's comment
                    cut = text.index("\n")
                    text = text[:cut] + f"\tSegment {k + 1}" + text[cut:]
                    first = False
                fh.write(text)
            written += n_seg
    return written


def _naive_read(path: Path) -> int:
    """A per-line Python parser of the same file: what the C parser replaces."""
    rows = []
    with open(path, encoding="cp1252") as fh:
        marks = 0
        for line in fh:
            if line.startswith("***End_of_Header***"):
                marks += 1
                continue
            if marks < 2 or line.startswith("X_Value"):
                continue
            fields = line.rstrip("\n").split("\t")
            rows.append([float(f.replace(",", ".")) for f in fields[:5]])
    return len(np.asarray(rows))


def _best_time(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


_PEAK_SCRIPT = """
import json, sys
from pathlib import Path
from labfric.instruments.tribometer import TribometerReader
from labfric.benchmarks.io_tribometer import CHANNELS, write_lvm, _resident_MB
reader = TribometerReader()
warm = Path(sys.argv[2])
write_lvm(warm, 20000)
reader.read(warm, channels=CHANNELS)  # imports and first-call costs are not the file's
before, _ = _resident_MB(reset_peak=True)
m = reader.read(Path(sys.argv[1]), channels=CHANNELS)[0]
_, peak = _resident_MB()
kept = m.data.memory_usage().sum() + (m.extra.memory_usage().sum() if m.extra is not None else 0)
print(json.dumps({"peak_MB": peak - before, "result_MB": float(kept) / 1e6}))
"""


def _resident_MB(reset_peak: bool = False) -> tuple[float, float]:
    """Current and peak resident memory of this process (MB), from /proc/self/status (Linux).
    ``reset_peak`` first resets the peak (VmHWM) to the current size, so the peak that follows
    is that of the code run afterwards, not of the imports before it."""
    if reset_peak:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    values = {}
    with open("/proc/self/status") as fh:
        for line in fh:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                values[key] = float(rest.split()[0]) * 1024 / 1e6
    return values["VmRSS"], values["VmHWM"]


def _peak_memory(path: Path) -> tuple[float | None, float | None]:
    """Growth of the peak resident memory (MB) of a fresh process while it reads ``path`` once,
    and the size (MB) of the measurement it returns; (None, None) off Linux."""
    import json
    import subprocess
    import sys

    try:
        _resident_MB(reset_peak=True)
    except OSError:  # not Linux: no per-run peak to read
        return None, None
    out = subprocess.run([sys.executable, "-c", _PEAK_SCRIPT, str(path), str(path.with_suffix(".warm.lvm"))],
                         capture_output=True, text=True, check=True)
    values = json.loads(out.stdout.strip().splitlines()[-1])
    return values["peak_MB"], values["result_MB"]


def run(quick: bool = False) -> list[Table]:
    from labfric.instruments.tribometer import TribometerReader

    reader = TribometerReader()
    # quick: the 1 and 10 MB files, read once (the segment and 100 MB rows take half a minute)
    sizes = [(1, 1), (10, 1)] + ([] if quick else [(10, 2000), (100, 1)])
    table = Table(
        title="Tribometer reader: LabVIEW .lvm (German locale) read time and memory",
        columns=["file_MB", "segments", "rows", "read_s", "MB_per_s", "peak_rss_growth_MB",
                 "result_MB", "peak_per_file_size"],
    )
    baseline = ""
    with tempfile.TemporaryDirectory(prefix="labfric_bench_tribometer_") as tmp:
        for size_mb, segments in sizes:
            path = Path(tmp) / f"run_{size_mb}MB_{segments}seg.lvm"
            rows = write_lvm(path, size_mb * 1_000_000, segments=segments)
            file_mb = path.stat().st_size / 1e6

            def read(path=path, rows=rows):
                with warnings.catch_warnings():  # the last segment declares the planned Samples (a warning)
                    warnings.simplefilter("ignore")
                    m = reader.read(path, channels=CHANNELS)[0]
                if m.n_rows != rows:
                    raise AssertionError(f"read {m.n_rows} rows of {rows}")
                return m

            seconds = _best_time(read, repeat=1 if quick or size_mb > 10 else 3)
            peak, result = _peak_memory(path)
            table.add(round(file_mb, 2), segments, rows, seconds, file_mb / seconds, peak, result,
                      None if peak is None else peak / file_mb)
            if size_mb == 1 and segments == 1:
                naive_s = _best_time(lambda path=path: _naive_read(path), repeat=1)
                baseline = (f"per-line Python parser on the {file_mb:.2f} MB file: {naive_s:.3f} s "
                            f"({file_mb / naive_s:.1f} MB/s; numbers only, no velocity or units)")
            path.unlink()
    table.notes.append(baseline)
    table.notes.append("read_s includes unit conversion and the velocity from the position's derivative "
                       "(Savitzky-Golay); result_MB is what the Measurement holds (canonical columns + "
                       "extra channels); the machine is shared, so times scatter")
    return [table]
