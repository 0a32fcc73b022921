"""The spectral solver's shortcuts (issue 21) against independent truths: the ladder's per-speed
stop against a finer solve, the constrained CG's carried A x (sparse column corrections) against
a general-purpose quadratic-programming solver."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import fft
from scipy.optimize import minimize

from labfric.contact import cg
from labfric.contact.spectral import ViscoelasticBlock, polonsky_keer, solve_curve, solve_steady_contact
from labfric.contact.substrates import parse_substrate
from labfric.models.viscoelastic import PronySeries


def test_per_speed_ladder_stop_is_bounded_by_a_finer_solve():
    """A sinusoid (2 mm, 0.2 mm amplitude) at 0.1 MPa: the slow speed's contact needs 1024 points,
    the others meet the tolerance at 512 and stop there. Each speed's estimate must bound its
    actual error, taken against a solve at 4x its resolution with a tight iteration."""
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    profile = parse_substrate("sine:wavelength=2e-3,amplitude=2e-4")
    speeds, pressure, tolerance = [1e-4, 1e-2, 1.0], 0.1e6, 0.01
    curve = solve_curve(profile, block, pressure, speeds, tolerance=tolerance)
    assert curve.converged
    assert len(set(curve.resolutions)) > 1, curve.resolutions   # the rule acted
    assert curve.resolution == max(curve.resolutions)
    for v, state, estimate in zip(speeds, curve.states, curve.error_estimate):
        assert estimate <= tolerance
        n = state.x_m.size
        fine = solve_steady_contact(profile, block, pressure, v, 4 * n, tol=1e-8)
        error = abs(state.mu / fine.mu - 1.0)
        assert error <= estimate, (v, n, error, estimate)


def _qp_truth(w_hat, z, mean):
    """min 1/2 p.W p - p.z, p >= 0, mean p = mean, by SLSQP on the dense circulant W."""
    n = z.size
    kernel = fft.irfft(w_hat, n=n)
    W = np.array([np.roll(kernel, j) for j in range(n)]).T
    result = minimize(lambda p: 0.5 * p @ W @ p - p @ z, np.full(n, mean), jac=lambda p: W @ p - z,
                      bounds=[(0.0, None)] * n, method="SLSQP",
                      constraints=[{"type": "eq", "fun": lambda p: p.mean() - mean, "jac": lambda p: np.full(n, 1.0 / n)}],
                      options={"ftol": 1e-15, "maxiter": 1000})
    assert result.success, result.message
    return result.x


@pytest.mark.parametrize("seed", [0])
def test_constrained_cg_with_sparse_corrections_matches_a_qp_solver(seed, monkeypatch):
    """A rough periodic profile on 64 points, compliance 1/|k| (an elastic half-space in units),
    partial contact: Polonsky-Keer with A x carried through clipping steps by column corrections
    gives the minimiser that SLSQP finds; and it did carry A x through such steps."""
    n = 64
    rng = np.random.default_rng(seed)
    x = np.arange(n) / n
    z = 0.5 * np.cos(2 * np.pi * x) + 0.05 * sum(rng.normal() * np.cos(2 * np.pi * m * x + rng.uniform(0, 6.3)) / m
                                                  for m in range(2, 12))
    k = np.arange(n // 2 + 1, dtype=float)
    w_hat = np.zeros(k.size)
    w_hat[1:] = 1.0 / k[1:]
    truth = _qp_truth(w_hat, z, 0.05)
    assert 0 < np.count_nonzero(truth > 1e-9) < n       # partial contact

    calls = {"columns": 0}
    original = cg.constrained_cg

    def counting(*args, apply_columns=None, **kwargs):
        def columns(at, values):
            calls["columns"] += 1
            return apply_columns(at, values)
        return original(*args, apply_columns=columns, **kwargs)

    monkeypatch.setattr("labfric.contact.spectral.constrained_cg", counting)
    p, _, _ = polonsky_keer(w_hat, z, 0.05, tol=1e-13)
    assert calls["columns"] > 0
    assert np.abs(p - truth).max() <= 1e-5 * truth.max()


def test_recycled_direction_reaches_the_tight_solution_with_fewer_iterations(monkeypatch):
    """The loose sub-problems start along a direction conjugate to the last one's
    (``spectral.RECYCLE_OUTER_LIMIT``): on the sample granite at 0.1 m/s, 0.26 MPa, 8192 points
    from the 4096-point rung, the solve at the ladder's tolerance must be as close to a solve at a
    10^4 times tighter tolerance as its bound promises (relative W-norm of the pressure below the
    tolerance, mu within 1e-4) and take fewer CG iterations than with plain restarts."""
    import math

    from labfric.contact import spectral
    from labfric.contact.substrates import read_profile_file
    from labfric.sample import sample_dir

    profile = read_profile_file(sample_dir() / "profilometer_gwyddion.txt")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    speed, pressure, tol, n = 0.1, 0.26e6, 1e-5, 8192
    state = None
    for m in (1024, 2048, 4096):
        state = solve_steady_contact(profile, block, pressure, speed, m, tol=tol, p_start=spectral._refined(state, m))
    start = spectral._refined(state, n)
    recycled = solve_steady_contact(profile, block, pressure, speed, n, tol=tol, p_start=start)
    monkeypatch.setattr(spectral, "RECYCLE_OUTER_LIMIT", 0)
    plain = solve_steady_contact(profile, block, pressure, speed, n, tol=tol, p_start=start)
    tight = solve_steady_contact(profile, block, pressure, speed, n, tol=1e-9, p_start=start)
    _, _, w, _ = spectral._operators(block, profile.period_m, n, speed)
    weights = spectral._rfft_weights(n)

    def w_norm(p):
        p_hat = fft.rfft(p)
        return math.sqrt(float((weights[1:] * w[1:] * np.abs(p_hat[1:]) ** 2).sum()))

    for s in (recycled, plain):
        assert s.iteration_converged
        assert w_norm(s.pressure_Pa - tight.pressure_Pa) / w_norm(tight.pressure_Pa) < tol
        assert abs(s.mu / tight.mu - 1.0) < 1e-4
    assert recycled.inner_iterations < plain.inner_iterations, (recycled.inner_iterations, plain.inner_iterations)
