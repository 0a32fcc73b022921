"""Scheduling a sweep of small steps (suite ``scenes``): the runner's overhead per step and the
speed-up of the local process pool and of a loopback Dask cluster against one process.

The sweep: N variants of one hysteresis step (spectral, a 1 um sine, one speed: tens of
milliseconds each), every variant at another pressure, so no two steps share a key. Each backend
starts from an empty store and writes no report, so the table measures computing and
scheduling, not rendering. overhead per step = (wall time - compute time / workers) / N, compute
time = the sum of the steps' own wall times.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings
from pathlib import Path

from labfric.bench import Table


def _scene(folder: Path, n: int) -> Path:
    pressures = ", ".join(f"{0.05e6 + 0.45e6 * k / max(1, n - 1):.6g}" for k in range(n))
    scene = folder / "sweep.toml"
    scene.write_text(f'''[scene]
name = "bench sweep"
[material]
name = "H-CB40"
[substrate]
profile = "sine:wavelength=1e-3,amplitude=1e-6"
[conditions]
speeds_m_s = [1e-2]
[sweep]
"conditions.pressure_Pa" = [{pressures}]
[steps.hysteresis]
inputs = []
params = {{ resolution = 64 }}
''', encoding="utf-8")
    return scene


def _run(reg, scene: Path, out: Path, **kw):
    from labfric.runner import run_scene

    t0 = time.perf_counter()
    sweep = run_scene(reg, scene, out=str(out), report=False, progress=False, **kw)
    wall = time.perf_counter() - t0
    compute = sum(o.results[s].info.get("wall_time_s", 0.0) for o in sweep.outcomes for s in o.executed)
    return sweep, wall, compute


def run(quick: bool = False) -> list[Table]:
    from labfric.registry import build_registry

    n = 20 if quick else 100
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
    table = Table(f"Scheduling a sweep of {n} small hysteresis steps (empty store, no report)",
                  ["backend", "workers", "steps", "wall_s", "compute_s", "overhead_ms_per_step", "speed_up"])
    cores = os.cpu_count() or 1
    with tempfile.TemporaryDirectory(prefix="labfric-bench-") as tmp:
        tmp = Path(tmp)
        scene = _scene(tmp, n)
        results = {}
        sweep, wall1, compute1 = _run(reg, scene, tmp / "serial", jobs=1)
        results["serial"] = sweep
        table.add("one process", 1, n, wall1, compute1, 1e3 * (wall1 - compute1) / n, 1.0)
        sweep, wall, compute = _run(reg, scene, tmp / "pool", jobs=cores)
        table.add("local process pool", cores, n, wall, compute, 1e3 * (wall - compute / cores) / n, wall1 / wall)
        results["pool"] = sweep
        if not quick:
            try:
                from distributed import LocalCluster
            except ImportError:
                table.notes.append("Dask row skipped: distributed is not installed (pip install 'labfric[cluster]')")
            else:
                with LocalCluster(n_workers=cores, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as cluster:
                    sweep, wall, compute = _run(reg, scene, tmp / "dask", scheduler=cluster.scheduler_address)
                table.add("Dask, loopback cluster", cores, n, wall, compute, 1e3 * (wall - compute / cores) / n,
                          wall1 / wall)
                results["dask"] = sweep
    reference = [o.results["hysteresis"].data["mu_hys"] for o in results["serial"].outcomes]
    same = all([o.results["hysteresis"].data["mu_hys"] for o in s.outcomes] == reference for s in results.values())
    table.notes.append(f"every backend gives the same mu_hys for all {n} variants: {same}")
    table.notes.append(f"this machine: {cores} cores; the pool starts at the first step to compute (fork on Linux)")
    speed_up = wall1 / table.rows[1][3]
    # a quick sweep is too short for the pool's start-up to pay off: judged in the full run only
    table.target(f"speed-up of the local pool > 1.5 on {cores} cores", None if quick else speed_up > 1.5,
                 f"{speed_up:.2f}" + (" (quick: not judged)" if quick else ""))
    worst = max(r[5] for r in table.rows)
    table.target("overhead per step < 50 ms", worst < 50, f"worst {worst:.0f} ms")
    return [table]
