"""Benchmark of the steady-state periodic (spectral) hysteresis solver (suite ``fe``).

Tables:
1. The thesis case: H-CB40 (Table 18), multi-indenter (2 mm, 2 mm, 210 um tip), 0.26 MPa, a
   13-speed mu(v) curve from 1e-4 to 1 m/s. For each resolution (surface points per period): the
   wall time of the whole curve (one process, and ``workers=2``) and the largest relative error of
   mu, of the contact area and of the energy balance against a converged reference (32768 points,
   iteration tolerance 1e-9; 16384 in quick mode).
2. Full contact on a small-amplitude sinusoid, standard linear solid, 13 speeds through the loss
   peak: error against the closed form mu = (k h)^2 E''(kv)/(4 (1 - nu^2) p0) (half-space) and
   against the layer formula (kH = 1), and the time.
3. The iteration: solver tolerance against outer iterations, the contraction factor
   q = max sin(delta) and the error of mu, at the highest speed.
4. A measured rough profile: the sample granite (4096 heights 25 um apart over 102 mm, H = 0.8,
   313 um plateau of the HDC), H-CB40, 0.26 MPa, 10 mm block, one speed: mu, the energy
   cross-check and the contact area against the surface points, for the band-limited (fourier)
   and the piecewise-linear interpolation between the samples, with the time of one solve. The
   error is against the Richardson limit of the band-limited sequence (second order).
5. One constrained-CG iteration on the sample granite's elastic sub-problem, in FFT pairs of its
   size (what the iteration must do) at 16384 (quick) and 65536 points.
6. (full suite only) The demo's hysteresis_granite step through the runner (its scene, 2 workers):
   step time, CPU, the load average, each speed's points and kind of estimate, the error
   estimate, against issue 21's before (three rounds; mu per speed within the estimate).
7. (full suite only) The demo's steps (the whole sample scene, no report): the steps phase and
   the granite step's time inside it, against issue 21's third round.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from labfric.bench import Table

SPEEDS_M_S = [float(v) for v in np.logspace(-4.0, 0.0, 13)]
PRESSURE_PA = 0.26e6


def _thesis_case():
    from labfric.contact.spectral import ViscoelasticBlock
    from labfric.contact.substrates import parse_substrate
    from labfric.models.viscoelastic import PronySeries

    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    return parse_substrate("multi-indenter"), block


def _curve(profile, block, n, tol, workers=1):
    """Every speed at one resolution, each from a cold start (one rung), in a pool of ``workers``."""
    from labfric.contact.spectral import _solve_one

    t0 = time.perf_counter()
    jobs = [(profile, block, PRESSURE_PA, v, n, tol, None) for v in SPEEDS_M_S]
    if workers > 1:
        from labfric.processes import worker_pool

        with worker_pool(min(workers, len(jobs))) as pool:
            states = list(pool.map(_solve_one, sorted(jobs, key=lambda j: j[3])))
        states = sorted(states, key=lambda s: SPEEDS_M_S.index(s.speed_m_s))
    else:
        states = [_solve_one(j) for j in jobs]
    return states, time.perf_counter() - t0


def ladder_table(quick: bool = False) -> Table:
    profile, block = _thesis_case()
    n_ref = 16384 if quick else 32768
    reference, t_ref = _curve(profile, block, n_ref, 1e-9)
    mu_ref = np.array([s.mu for s in reference])
    area_ref = np.array([s.contact_fraction for s in reference])
    table = Table("hysteresis spectral: H-CB40 on the multi-indenter, 13 speeds 1e-4..1 m/s, 0.26 MPa",
                  ["points", "time_s", "time_2_workers_s", "mu_max_rel_error", "area_max_rel_error",
                   "energy_balance_max", "max_outer_iterations"])
    resolutions = (256, 512, 1024, 2048, 4096) if quick else (256, 512, 1024, 2048, 4096, 8192)
    for n in resolutions:
        # solver tolerance 1e-5: a thousandth of the 1 % target, as solve_curve uses
        states, t1 = _curve(profile, block, n, 1e-5)
        _, t2 = _curve(profile, block, n, 1e-5, workers=2)
        mu = np.array([s.mu for s in states])
        area = np.array([s.contact_fraction for s in states])
        balance = max(abs(s.mu - s.mu_energy) / s.mu for s in states)
        table.add(n, t1, t2, float(np.max(np.abs(mu / mu_ref - 1))), float(np.max(np.abs(area / area_ref - 1))),
                  float(balance), max(s.outer_iterations for s in states))
    table.notes.append(f"reference: {n_ref} points, iteration tolerance 1e-9, computed in {t_ref:.1f} s; "
                       f"mu from {mu_ref.min():.4f} to {mu_ref.max():.4f}")
    at_4096 = [r for r in table.rows if r[0] == 4096]
    table.target("13 speeds at 4096 points in under 2 s with mu within 1 % of the reference",
                 bool(at_4096) and at_4096[0][1] < 2 and at_4096[0][3] < 0.01,
                 f"{at_4096[0][1]:.2f} s, {at_4096[0][3]:.2%}" if at_4096 else "not run")
    return table


def full_contact_table(quick: bool = False) -> Table:
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import SineProfile
    from labfric.models.viscoelastic import PronySeries

    G_inf, G_1, tau = 1.0e6, 9.0e6, 1.0e-2
    sls = PronySeries.from_arrays(G_inf + G_1, [G_1 / (G_inf + G_1)], [tau], G_inf / (G_inf + G_1))
    wavelength, h, p0 = 2e-3, 2e-6, 0.3e6
    k = 2.0 * math.pi / wavelength
    peak = math.sqrt((G_inf + G_1) / G_inf) / tau
    speeds = [peak * f / k for f in np.logspace(-2, 2, 13)]
    H = 1.0 / k
    s = k * H
    S = (math.sinh(2 * s) - 2 * s) / (math.cosh(2 * s) + 2 * s * s + 1.0)
    table = Table("hysteresis spectral: full contact on a sinusoid, standard linear solid, 13 speeds",
                  ["points", "block", "time_s", "mu_max_rel_error"])
    for n in (16, 64, 256):
        for label, height in (("half-space", None), ("layer kH=1", H)):
            block = ViscoelasticBlock(sls, 0.5, height)
            t0 = time.perf_counter()
            errors = []
            for v in speeds:
                wt = k * v * tau
                G = G_inf + G_1 * wt * wt / (1 + wt * wt) + 1j * G_1 * wt / (1 + wt * wt)
                K = 2.0 * G * k if height is None else 2.0 * G * k / S
                amplitude = h if height is None else h * 0.1
                expected = k * amplitude ** 2 * K.imag / (2 * p0)
                mu = solve_steady_contact(SineProfile(wavelength, amplitude), block, p0, v, n).mu
                errors.append(abs(mu / expected - 1))
            table.add(n, label, time.perf_counter() - t0, max(errors))
    table.notes.append("closed form: mu = k h^2 Im K/(2 p0), K = 2 G* k (half-space) or 2 G* k / S(kH) (layer)")
    return table


def iteration_table(quick: bool = False) -> Table:
    from labfric.contact.spectral import solve_steady_contact

    profile, block = _thesis_case()
    n, v = 2048, 1.0
    reference = solve_steady_contact(profile, block, PRESSURE_PA, v, n, tol=1e-11)
    table = Table(f"hysteresis spectral: iteration at v = {v:g} m/s, {n} points",
                  ["tolerance", "outer_iterations", "inner_iterations", "contraction_q", "time_s", "mu_rel_error"])
    for tol in (1e-2, 1e-3, 1e-4, 1e-6, 1e-8):
        state = solve_steady_contact(profile, block, PRESSURE_PA, v, n, tol=tol)
        table.add(tol, state.outer_iterations, state.inner_iterations, state.contraction, state.wall_time_s,
                  abs(state.mu / reference.mu - 1))
    table.notes.append("the W-norm error contracts by q = max sin(delta_n) per outer iteration (proven bound)")
    return table


def granite_table(quick: bool = False) -> Table:
    from labfric.contact.spectral import ViscoelasticBlock, solve_steady_contact
    from labfric.contact.substrates import read_profile_file
    from labfric.models.viscoelastic import PronySeries

    from labfric.sample import sample_dir

    path = sample_dir() / "profilometer_gwyddion.txt"
    fourier = read_profile_file(path)
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    v = 0.1
    ladder = (4096, 8192, 16384) if quick else (4096, 8192, 16384, 32768, 65536)
    rows = {}
    for mode in ("fourier", "linear"):
        profile = fourier.reinterpolated(mode)
        for n in ladder:
            state = solve_steady_contact(profile, block, PRESSURE_PA, v, n, tol=1e-5)
            rows[mode, n] = state
    mus = [rows["fourier", n].mu for n in ladder]
    limit = mus[-1] + (mus[-1] - mus[-2]) / 3.0  # Richardson, second order
    table = Table(f"hysteresis spectral: sample granite (102 mm, 4096 samples), H-CB40, {v:g} m/s, 0.26 MPa",
                  ["interpolation", "points", "time_s", "mu", "mu_energy", "contact_area", "mu_rel_error"])
    for (mode, n), state in rows.items():
        table.add(mode, n, state.wall_time_s, state.mu, state.mu_energy, state.contact_fraction,
                  abs(state.mu / limit - 1.0))
    table.notes.append(f"error against the Richardson limit mu = {limit:.5f} of the fourier sequence")
    table.notes.append("linear: the kinks at the samples are roughness of the interpolation's own making, "
                       "resolved ever more finely as the grid is refined")
    return table


def cg_iteration_table(quick: bool = False) -> Table:
    """What one iteration of the constrained CG costs against what it must do: the elastic sub-problem
    of the sample granite (H-CB40's 0.1 m/s storage compliance, 0.26 MPa, from uniform pressure) at
    16384 (quick) / 65536 points, its time per iteration in units of one rfft + irfft pair of its
    size. An iteration needs three of them (A x, A t, the preconditioner), fewer while A x is
    carried; the rest is vector work, which the target bounds (issue 21: it was the larger part)."""
    from labfric.contact import spectral
    from labfric.contact.spectral import ViscoelasticBlock, polonsky_keer
    from labfric.contact.substrates import read_profile_file
    from labfric.models.viscoelastic import PronySeries
    from labfric.sample import sample_dir

    profile = read_profile_file(sample_dir() / "profilometer_gwyddion.txt")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    table = Table("hysteresis spectral: one constrained-CG iteration on the sample granite (elastic sub-problem)",
                  ["points", "iterations", "time_s", "ms_per_iteration", "fft_pairs_per_iteration", "contact_area"])
    worst = 0.0
    for n in ((16384,) if quick else (16384, 65536)):
        _, z, _ = profile.sample(n)
        _, _, w, _ = spectral._operators(block, profile.period_m, n, 0.1)
        f = np.random.default_rng(0).random(n)
        spectral._apply(w, f, n)                   # plan the FFTs before timing
        t = time.process_time()
        pairs = 0
        while pairs < 50 or time.process_time() - t < 0.2:
            spectral._apply(w, f, n)
            pairs += 1
        pair = (time.process_time() - t) / pairs
        t = time.process_time()
        p, iterations, _ = polonsky_keer(w, z, PRESSURE_PA, tol=1e-8)
        elapsed = time.process_time() - t
        cost = elapsed / iterations / pair
        worst = max(worst, cost)
        table.add(n, iterations, elapsed, 1e3 * elapsed / iterations, cost, float(np.mean(p > 0.0)))
    table.notes.append("CPU time of this process; issue 21 before: 24 of 44 s of a serial granite profile in "
                       "cg.py's own numpy work (boolean gathers), beside the FFTs; measured on the loaded "
                       "machine with the gathers: 4.1-6.7 FFT pairs per iteration, without: 3.4-4.7")
    table.target("an iteration costs at most 4.5 FFT pairs of its size", worst <= 4.5,
                 f"{worst:.1f} FFT pairs per iteration")
    return table


#: issue 21, measured on main before the speed-ups of this table's note: the demo's step 8.7 s
#: (quiet, 2 workers), serial CPU 17.4 s quiet (30.5 s loaded), error estimate 0.007249
DEMO_GRANITE_BEFORE = {"step_s": 8.7, "cpu_s": 17.4, "estimate": 0.007249}

#: issue 21, second round (main at 970da71, before the Richardson estimate and the pooled
#: dissipation profiles): the step alone 3.8 s quiet (4.6-5.2 s inside ``labfric demo``), CPU of the step's
#: run about 8-10 s over its workers, the curve's serial CPU 5.4 s (4.0 s of it the 32768- and
#: 65536-point rungs), 0.8 s of dissipation profiles after the pool, error estimate 0.007241
DEMO_GRANITE_ROUND2_BEFORE = {"step_s": 3.8, "curve_serial_cpu_s": 5.42, "estimate": 0.007241}

#: issue 21, third round (main at 485246c, quiet, load 0.4): the step alone 3.68 s, inside
#: ``labfric demo`` 5.1 s (4.2-5.4 s), the demo's steps phase 7.6 s; estimate 0.006279 and mu per
#: speed (0.1, 1, 10, 100 mm/s) as below: what this round must keep (each mu within the estimate)
DEMO_GRANITE_ROUND3_BEFORE = {"step_s": 3.68, "step_in_demo_s": 5.1, "steps_phase_s": 7.6, "estimate": 0.006279,
                              "mu": [0.026684478, 0.032361746, 0.055194180, 0.113290199]}


def _run_scene_with_cpu(reg, scene, **kwargs):
    """``run_scene`` of ``scene`` into a temporary folder, without report or progress lines, and the
    CPU seconds it took: this process' and its finished worker processes' (the pools)."""
    import resource
    import tempfile
    import warnings
    from pathlib import Path

    from labfric.runner import run_scene

    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            outcome = run_scene(reg, scene, out=str(Path(tmp) / "out"), report=False, progress=False, **kwargs)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = time.process_time() - cpu + (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return outcome, cpu


def demo_granite_step_table(quick: bool = False) -> Table:
    """The demo's ``hysteresis_granite`` step as the demo runs it: the sample scene with ``--only
    hysteresis_granite`` from an empty store (its mastering and prony steps first, under a second),
    the step in this process with its two workers. Step time (the runner's), CPU of this process and
    its workers over the whole run, the error estimate, and the solver's work per rung. Run twice
    with ``quick`` False (the better time counts: the machine is shared)."""
    import warnings
    from pathlib import Path

    from labfric.registry import build_registry
    from labfric.sample import sample_dir

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
    scene = Path(sample_dir()) / "scene.toml"
    table = Table("hysteresis spectral: the demo's hysteresis_granite step (4 speeds, tolerance 0.01, 2 workers)",
                  ["run", "step_s", "cpu_s", "load_1min", "points", "points_per_speed", "estimate_kinds",
                   "cg_iterations_top_rung", "max_error_estimate"])
    best = None
    for run in range(1 if quick else 2):
        outcome, cpu = _run_scene_with_cpu(reg, scene, only=["hysteresis_granite"], jobs=1)
        if "hysteresis_granite" not in outcome.results:
            table.notes.append(f"run {run + 1}: the step failed ({', '.join(outcome.failed)})")
            continue
        data = outcome.results["hysteresis_granite"].data
        step = float(outcome.seconds["hysteresis_granite"])
        table.add(run + 1, step, cpu, os.getloadavg()[0], data["resolution"],
                  ", ".join(map(str, data.get("resolution_per_speed", []))),
                  ", ".join(data.get("error_estimate_kind_per_speed", [])),
                  ", ".join(map(str, data["solver"]["inner_iterations"])), data["error_estimate"])
        if best is None or step < best[0]:
            best = (step, cpu, data["error_estimate"], data["mu_hys"])
    b = DEMO_GRANITE_BEFORE
    table.notes.append(f"issue 21 before: step {b['step_s']} s quiet, serial CPU {b['cpu_s']} s quiet, estimate "
                       f"{b['estimate']}; speed-ups: warm-started sub-problems preconditioned with w^-1, loose "
                       "sub-problems capped at 20 CG iterations, each speed stops at its own rung, the largest "
                       "jobs first, A x carried through sparse clips by kernel columns, the preconditioner in single precision")
    r2 = DEMO_GRANITE_ROUND2_BEFORE
    table.notes.append(f"second round before (main at 970da71): step {r2['step_s']} s alone quiet (4.6-5.2 s in the "
                       f"demo), the curve's serial CPU {r2['curve_serial_cpu_s']} s, estimate {r2['estimate']}; then: "
                       "the dissipation profiles in the pool and without per-depth complex divisions, the "
                       "sub-problem's operator made once per solve and rfft(p) carried between outer iterations, "
                       "at least 5 CG iterations per loose sub-problem (FFT work of the curve 7.44 -> 6.59 G), "
                       "0.1 m/s estimated by the Richardson tail of its four settled rungs (0.0072 -> 0.0017)")
    r3 = DEMO_GRANITE_ROUND3_BEFORE
    table.notes.append(f"third round before (main at 485246c): step {r3['step_s']} s alone quiet, {r3['step_in_demo_s']} s "
                       f"in the demo, estimate {r3['estimate']}; then: each speed up its own ladder without waiting "
                       "for the others' rungs (the same states), the loose sub-problems' CG starting along a "
                       "direction conjugate to the last one's (CG iterations of the curve 3071 -> 2253; on "
                       "the top rungs 134, 148, 187, 446 -> 62, 64, 116, 330), and in a run the step alone on "
                       "the cores (demo_steps_table)")
    table.notes.append("a 4 s step on 2 workers allows at most 8 s of CPU; load_1min: the machine's load "
                       "average when the run ended (the machine is shared: wall time is only meaningful quiet); "
                       "cg_iterations_top_rung: each speed's CG iterations on its last rung, the work figure "
                       "that load does not change (main at 970da71: 139, 155, 193, 434)")
    if best is None:
        table.target("the demo's granite step under 4 s (quiet 2-core machine)", False, "the step failed")
        return table
    step, cpu, estimate, mu = best
    table.target("the demo's granite step under 4 s (quiet 2-core machine)", step < 4.0,
                 f"{step:.1f} s, load average {os.getloadavg()[0]:.1f}")
    table.target("CPU of the step under 8 s (2 workers x 4 s)", cpu < 8.0, f"{cpu:.1f} s")
    table.target(f"error estimate unchanged or better (<= {r3['estimate']})", round(estimate, 6) <= r3["estimate"],
                 f"{estimate:.6f}")
    moved = max(abs(a / b - 1.0) for a, b in zip(mu, r3["mu"]))
    table.target("mu per speed within the estimate of the third round's", moved <= r3["estimate"],
                 f"largest relative change {moved:.2g}")
    return table


def demo_steps_table(quick: bool = False) -> Table:
    """The sample scene's steps as ``labfric demo`` computes them (every step, the run's default
    pool of the machine's cores, an empty store; no report): the steps phase, the granite step's
    time inside it, the CPU of the run's processes, the load. The granite step (2 workers of its
    own) competes here with the other steps for the cores, which it does not in
    ``demo_granite_step_table``."""
    import warnings
    from pathlib import Path

    from labfric.registry import build_registry
    from labfric.sample import sample_dir

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
    scene = Path(sample_dir()) / "scene.toml"
    table = Table("hysteresis spectral: the demo's steps (sample scene, no report, default pool)",
                  ["run", "steps_s", "granite_step_s", "cpu_s", "load_1min", "max_error_estimate"])
    best = None
    for run in range(1 if quick else 2):
        outcome, cpu = _run_scene_with_cpu(reg, scene)
        if "hysteresis_granite" not in outcome.results:
            table.notes.append(f"run {run + 1}: the granite step failed ({', '.join(outcome.failed)})")
            continue
        steps, step = float(outcome.timing["steps_s"]), float(outcome.seconds["hysteresis_granite"])
        table.add(run + 1, steps, step, cpu, os.getloadavg()[0],
                  outcome.results["hysteresis_granite"].data["error_estimate"])
        if best is None or steps < best[0]:
            best = (steps, step)
    r3 = DEMO_GRANITE_ROUND3_BEFORE
    table.notes.append(f"third round before (main at 485246c, quiet): steps {r3['steps_phase_s']} s, the granite step "
                       f"{r3['step_in_demo_s']} s in them (its two workers beside a third process on 2 cores); then: "
                       "ready steps start most critical first, a step with its own pool alone on the cores "
                       "(labfric.run.execute.start_most_critical)")
    if best is None:
        table.target("the granite step under 4 s inside the demo's steps (quiet 2-core machine)", False, "failed")
        return table
    steps, step = best
    table.target("the granite step under 4 s inside the demo's steps (quiet 2-core machine)", step < 4.0,
                 f"{step:.1f} s, load average {os.getloadavg()[0]:.1f}")
    table.target("the demo's steps under 8 s (quiet 2-core machine)", steps < 8.0, f"{steps:.1f} s")
    return table


def run(quick: bool = False) -> list[Table]:
    tables = [ladder_table(quick), full_contact_table(quick), iteration_table(quick), granite_table(quick),
              cg_iteration_table(quick)]
    # the demo's granite step is 10-20 s of CPU, the demo's steps 15-25 s: the full suite only
    return tables + ([] if quick else [demo_granite_step_table(quick), demo_steps_table(quick)])
