"""The spectral ladder's Richardson stop (issue 21): the tail estimate against the exact tail of a
geometric sequence, the cases it must refuse, and a speed stopped by it against a 4x finer solve
on a crop of the sample granite (a measured-like rough profile, where the rule acts)."""

from __future__ import annotations

import numpy as np
import pytest

from labfric.contact.spectral import (UNRESOLVED_LOAD_LIMIT, ViscoelasticBlock, error_estimates,
                                      richardson_estimate, solve_curve, solve_steady_contact)
from labfric.contact.substrates import MeasuredProfile, read_profile_file
from labfric.models.viscoelastic import PronySeries
from labfric.sample import sample_dir


@pytest.mark.parametrize("ratio", [2.5, 4.0, 6.0])
def test_richardson_tail_is_the_exact_tail_of_a_geometric_sequence(ratio):
    """mu_k = L + c ratio^-k: the remaining error of the last term is sum_j d3 ratio^-j =
    d3 / (ratio - 1), exactly what the estimate must return (no gap, no floor)."""
    limit, c = 0.1, -0.02
    mus = [limit + c * ratio ** -k for k in range(4)]
    estimate = richardson_estimate(mus, mu_energy=mus[-1])
    assert estimate == pytest.approx(abs(mus[-1] - limit) / abs(mus[-1]), rel=1e-9)
    # the gap to the dissipation's mu and the floor, when larger, are the estimate
    assert richardson_estimate(mus, mu_energy=mus[-1] * 1.05) == pytest.approx(0.05, rel=1e-9)
    assert richardson_estimate(mus, mu_energy=mus[-1], floor=0.5) == 0.5


@pytest.mark.parametrize("mus", [
    [0.0275, 0.0268, 0.0265, 0.0266],        # a change of sign (the demo granite at 0.1 mm/s)
    [0.0472, 0.0532, 0.0549, 0.05505],       # ratios 3.6 and 12.6 (0.01 m/s): not one order
    [0.10, 0.13, 0.15, 0.163],               # ratios 1.5, 1.5: slower than first order
    [0.1, 0.11, 0.11, 0.11],                 # no difference at all
    [0.1, 0.11, 0.111],                      # three rungs only
])
def test_richardson_refuses_a_sequence_outside_its_asymptotic_range(mus):
    assert richardson_estimate(mus, mu_energy=mus[-1]) is None


def test_richardson_stop_is_bounded_by_a_finer_solve():
    """513 samples (12.8 mm, from sample 2300) of the sample granite as one period, H-CB40 at
    0.01 m/s and 0.1 MPa, tolerance 1 %: the rungs' own estimate at 4096 points is 3.3 % (the ladder
    would go on), the contact is resolved there (1.6 % of the load on patches under 5 points), the
    rungs' ratios agree and the Richardson estimate stops the speed. Its estimate must bound the
    actual error against a solve at 4x the points with a tight iteration."""
    full = read_profile_file(sample_dir() / "profilometer_gwyddion.txt")
    x, z, _ = full.sample(full.n_points - 1)       # the samples themselves (the interpolant passes through them)
    profile = MeasuredProfile(x[2300:2813] - x[2300], z[2300:2813], source="granite crop")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    pressure, speed, tolerance = 0.1e6, 0.01, 0.01
    curve = solve_curve(profile, block, pressure, [speed], tolerance=tolerance)
    state, estimate = curve.states[0], curve.error_estimate[0]
    assert curve.converged and curve.estimate_kind == ["richardson"]
    assert error_estimates([state], curve.coarse[0], curve.coarse[1])[0] > tolerance  # the rule saved rungs
    assert state.unresolved_load_fraction <= UNRESOLVED_LOAD_LIMIT
    assert estimate <= tolerance
    fine = solve_steady_contact(profile, block, pressure, speed, 4 * state.x_m.size, tol=1e-9)
    error = abs(state.mu / fine.mu - 1.0)
    assert error <= estimate, (state.x_m.size, error, estimate)


def test_richardson_stop_is_not_taken_on_an_unresolved_contact(monkeypatch):
    """The first 513 samples of the sample granite at 0.1 m/s, 0.1 MPa, ladder ending at 4096
    points: the four rungs' ratios agree, but 4 % of the load sits on patches narrower than 5
    points (the result's own warning); later rungs resolve them and can change the order, so the
    estimate stays the rungs' own (5.6 %), and only without the resolution test is it the tail."""
    full = read_profile_file(sample_dir() / "profilometer_gwyddion.txt")
    x, z, _ = full.sample(full.n_points - 1)
    profile = MeasuredProfile(x[:513], z[:513], source="granite crop")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    curve = solve_curve(profile, block, 0.1e6, [0.1], tolerance=0.01, max_resolution=4096)
    assert curve.states[0].unresolved_load_fraction > UNRESOLVED_LOAD_LIMIT
    assert curve.estimate_kind == ["rungs"] and curve.error_estimate[0] > 0.01 and not curve.converged
    monkeypatch.setattr("labfric.contact.spectral.UNRESOLVED_LOAD_LIMIT", 1.0)
    unguarded = solve_curve(profile, block, 0.1e6, [0.1], tolerance=0.01, max_resolution=4096)
    assert unguarded.estimate_kind == ["richardson"] and unguarded.error_estimate[0] < 0.01


def test_speeds_climb_their_ladders_without_waiting_for_each_other():
    """Each speed's rung starts when its own rung before is done (``_run_ladders``), on a pool of
    2: every speed's state must be exactly that of its own ladder solved by hand (each rung
    from the rung before's pressure, ``solve_steady_contact``), stopping at the same rung; the
    ladder's record has every resolution once with the speeds that solved it. 513 samples of the
    sample granite, H-CB40, 0.1 MPa, speeds whose ladders end at different rungs."""
    from labfric.contact.spectral import _refined, default_start_resolution

    full = read_profile_file(sample_dir() / "profilometer_gwyddion.txt")
    x, z, _ = full.sample(full.n_points - 1)
    profile = MeasuredProfile(x[2300:2813] - x[2300], z[2300:2813], source="granite crop")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), poisson=0.5, height_m=10e-3)
    speeds, tol = [1e-3, 0.01, 0.1], 0.05 * 1e-3   # the ladder's solver_tol at tolerance 0.05
    curve = solve_curve(profile, block, 0.1e6, speeds, tolerance=0.05, max_resolution=4096, workers=2)
    resolutions = curve.resolutions
    assert len(set(resolutions)) > 1          # the speeds stop at different rungs
    start = default_start_resolution(profile)
    for i, v in enumerate(speeds):
        state, n = None, start
        while n <= resolutions[i]:
            state = solve_steady_contact(profile, block, 0.1e6, v, n, tol=tol, p_start=_refined(state, n))
            n *= 2
        assert state.x_m.size == resolutions[i]
        assert curve.states[i].mu == state.mu and curve.states[i].inner_iterations == state.inner_iterations
    assert [r["resolution"] for r in curve.ladder] == [start << k for k in range(len(curve.ladder))]
    assert [r["speeds"] for r in curve.ladder] == [sum(1 for m in resolutions if m >= r["resolution"])
                                                    for r in curve.ladder]
