"""Squeeze-out, rupture and dewetting of a lubricant film per contact patch
(labfric.models.squeeze_out).

Truths: the closed-form Reynolds squeeze film of a rigid flat disc, h(t) = h0 / sqrt(1 + 4 h0^2 p t /
(3 eta R^2)), written out here; the rigid strip's squeeze film integrated numerically from its load
balance (Reynolds' parabolic pressure 6 eta (-dh/dt)(a^2 - x^2)/h^3, mean 4 eta (-dh/dt) a^2 / h^3,
i.e. dh/dt = -p h^3 / (4 eta a^2); scipy); the disjoining-pressure balance 2 |S| a_m^2 / h^3 = p;
water's molecular volume (30 A^3, i.e. a_m = 0.31 nm); a dry patch growing at v_d averaged over
residence times numerically; the limits S >= 0 -> 0, t_c -> inf -> the drained fraction, t_c -> 0 -> 0;
the identity alpha = mu_adh,wet / mu_adh,dry (Eq. 114) with the dry run's real contact the same micro
contacts as the wet run's: alpha = sum w phi f / sum w phi, written out by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from labfric.errors import InputError
from labfric.models import squeeze_out as so

ETA, P, R, H0 = 1.0e-3, 2.0e6, 100e-6, 1e-6


def test_rigid_disc_squeeze_film_is_the_closed_form_reynolds_solution():
    t = np.logspace(-6, 2, 30)
    expected = H0 / np.sqrt(1.0 + 4.0 * H0 ** 2 * P * t / (3.0 * ETA * R ** 2))
    assert so.squeeze_film_thickness(H0, t, P, ETA, R) == pytest.approx(expected, rel=1e-12)
    # the drain time is the inverse: from h0 to each h(t) takes t
    assert so.squeeze_time(expected, P, ETA, R, h_start=H0) == pytest.approx(t, rel=1e-9)
    # a flooded start (h0 = inf) drains to 1 nm in 3 eta R^2 / (4 p h^2)
    assert so.squeeze_time(1e-9, P, ETA, R) == pytest.approx(3 * ETA * R ** 2 / (4 * P * 1e-18), rel=1e-12)


def test_rigid_strip_squeeze_film_against_the_integrated_load_balance():
    from scipy.integrate import solve_ivp

    t_end = 0.5
    sol = solve_ivp(lambda t, h: -P * h ** 3 / (4.0 * ETA * R ** 2), (0.0, t_end), [H0], rtol=1e-10, atol=1e-16,
                    dense_output=True)
    t = np.linspace(0.0, t_end, 11)
    assert so.squeeze_film_thickness(H0, t, P, ETA, R, geometry="strip") == pytest.approx(sol.sol(t)[0], rel=1e-6)
    with pytest.raises(InputError, match="geometry"):
        so.squeeze_film_thickness(H0, t, P, ETA, R, geometry="cone")


def test_rupture_where_the_disjoining_suction_equals_the_squeezing_pressure():
    a_m = so.molecular_size(18.015e-3, 998.2)
    assert a_m == pytest.approx(30.0e-30 ** (1 / 3), rel=0.01)  # water: 30 A^3 per molecule
    S = -41.88e-3
    h_r = so.rupture_thickness(S, np.array([1e6, 4e6]), a_m)
    assert 2 * abs(S) * a_m ** 2 / h_r ** 3 == pytest.approx([1e6, 4e6], rel=1e-12)
    assert np.all(np.isnan(so.rupture_thickness(+5e-3, np.array([1e6]), a_m)))  # a stable film
    assert so.dewetting_speed(S, 2e-9, ETA, 5e6) == pytest.approx(S ** 2 / (2e-9 * ETA * 5e6))


def test_dry_patch_grows_at_the_dewetting_speed_and_its_residence_average():
    v_d, t_s, a = 0.02, 0.3, 1e-3
    t = np.array([0.1, 0.3, 0.35, 0.4])
    assert so.dry_radius(t, t_s, v_d) == pytest.approx([0.0, 0.0, 0.05 * v_d, 0.1 * v_d])
    # the patch's dry share, averaged over residence times 0..t_c, against a numerical average of
    # min(1, (r / a)^2)
    for t_c in (0.2, 0.32, 0.33, 0.36, 0.5, 5.0):
        tt = np.linspace(0.0, t_c, 400001)
        numeric = np.minimum(1.0, (so.dry_radius(tt, t_s, v_d) / a) ** 2).mean()
        assert float(so.patch_dry_fraction(t_c, t_s, a / v_d)) == pytest.approx(numeric, abs=2e-5)


def _liquid(S, eta=ETA):
    return so.Liquid("test", eta, 3.1e-10, 1482.0, S)


PATCHES = so.PatchSet(1e-3, np.array([200e-6, 20e-6]), np.array([2e6, 8e6]))


def test_limits_of_alpha():
    E = lambda f: np.full(np.shape(f), 8e6)  # noqa: E731
    # S >= 0: the film never ruptures
    assert so.evaluate(1e-6, PATCHES, _liquid(+3e-3), E)["alpha"] == 0.0
    # t_c -> inf: every patch with S < 0 ruptures and dries: the drained fraction is 1
    assert so.evaluate(1e-12, PATCHES, _liquid(-41.88e-3), E)["alpha"] == pytest.approx(1.0, abs=1e-6)
    # t_c -> 0: nothing dries
    assert so.evaluate(1e3, PATCHES, _liquid(-41.88e-3), E)["alpha"] == 0.0
    # in between, the small high-pressure patch dries first: alpha = its area share (20 / 220) times
    # its dry share, the large one still wet
    mid = so.evaluate(1e-3, PATCHES, _liquid(-41.88e-3), E)
    t_s = mid["t_s_s"]
    assert t_s[1] < 20e-6 / 1e-3 < t_s[0]
    f_small = so.patch_dry_fraction(20e-6 / 1e-3, t_s[1], 10e-6 / mid["v_d_m_s"][1])
    assert mid["alpha"] == pytest.approx(20 / 220 * f_small, rel=1e-12)
    # a more viscous liquid drains more slowly: less dry
    assert so.evaluate(1e-4, PATCHES, _liquid(-41.88e-3, eta=1.0), E)["alpha"] < \
        so.evaluate(1e-4, PATCHES, _liquid(-41.88e-3), E)["alpha"]


def test_alpha_curve_interpolates_between_solved_speeds_and_flags_the_rest():
    E = lambda f: np.full(np.shape(f), 8e6)  # noqa: E731
    sets = [so.PatchSet(1e-4, np.array([20e-6]), np.array([8e6])), so.PatchSet(1e-2, np.array([30e-6]), np.array([6e6]))]
    liquid = _liquid(-41.88e-3)
    curve = so.alpha_curve([1e-3, 1e-1], sets, liquid, E)
    a = so.evaluate(1e-3, sets[0], liquid, E)["alpha"]
    b = so.evaluate(1e-3, sets[1], liquid, E)["alpha"]
    assert curve["points"][0]["alpha_predicted"] == pytest.approx(0.5 * a + 0.5 * b, rel=1e-12)
    assert curve["outside_solved_speeds"] == [1e-1]
    assert not curve["points"][1]["within_solved_speeds"]


def test_contact_patches_of_a_periodic_pressure_field():
    x = np.arange(10) * 1e-6
    p = np.array([3, 3, 0, 0, 1, 2, 3, 0, 0, 6], float) * 1e6  # one patch wraps over the period's end
    w, pm = so.contact_patches(x, p)
    order = np.argsort(w)
    assert w[order] == pytest.approx([3e-6, 3e-6])
    assert sorted(pm) == pytest.approx([2e6, 4e6])
    assert so.contact_patches(x, np.zeros(10))[0].size == 0
    with pytest.raises(InputError):
        so.contact_patches(x, p[:5])


def test_a_surfactant_film_thicker_than_the_rupture_film_does_not_rupture():
    E = lambda f: np.full(np.shape(f), 8e6)  # noqa: E731
    h_r = so.rupture_thickness(-19e-3, PATCHES.pressures_Pa, 3.1e-10)  # about 1 nm
    soapy = so.Liquid("soapy", ETA, 3.1e-10, 1500.0, -19e-3, stable_film_m=4e-9)
    assert np.all(h_r < 4e-9)
    held = so.evaluate(1e-12, PATCHES, soapy, E)
    assert held["alpha"] == 0.0 and held["held_by_surfactant"] == 2
    # a thinner adsorbed film than h_r changes nothing
    thin = so.Liquid("soapy", ETA, 3.1e-10, 1500.0, -19e-3, stable_film_m=0.5e-9)
    plain = so.Liquid("soapy", ETA, 3.1e-10, 1500.0, -19e-3)
    assert so.evaluate(1e-4, PATCHES, thin, E)["alpha"] == so.evaluate(1e-4, PATCHES, plain, E)["alpha"]


def test_westergaard_contact_of_a_sinusoid():
    E_star, A, lam = 10e6, 4e-6, 20e-6
    p_star = math.pi * E_star * A / lam
    # the classic points: half the full-contact pressure gives half contact; p* and above: full
    phi, b = so.westergaard_contact(np.array([0.5 * p_star, p_star, 2 * p_star]), lam, A, E_star)
    assert phi == pytest.approx([0.5, 1.0, 1.0])
    assert b[0] == pytest.approx(5e-6)
    # light load: Hertz-like, the contact half-width grows as sqrt(p): b = (lambda / pi) sqrt(p / p*)
    small = 1e-6 * p_star
    assert so.westergaard_contact(small, lam, A, E_star)[1] == pytest.approx(lam / math.pi * 1e-3, rel=1e-6)


def test_two_scales_drain_the_bulk_then_break_the_film_and_keep_the_valleys_wet():
    E = lambda f: np.full(np.shape(f), 7.5e6)  # noqa: E731  E* = 10 MPa at nu = 0.5
    micro = so.MicroScale(20e-6, 4e-6)
    patches = so.PatchSet(1e-3, np.array([200e-6]), np.array([0.5 * math.pi * 10e6 * 4e-6 / 20e-6]))
    water = _liquid(-41.88e-3)
    # t_c -> inf: every micro contact (0.5 of the patch at half the full-contact pressure) is dry: alpha
    # = 1 of the real contact, the patch's dry area is half of it
    long = so.evaluate(1e-12, patches, water, E, micro=micro, frame="rubber")
    assert long["phi"][0] == pytest.approx(0.5, rel=1e-6)
    assert long["alpha"] == pytest.approx(1.0, rel=1e-6)
    assert long["dry_share_of_patch_area"] == pytest.approx(0.5, rel=1e-6)
    assert so.evaluate(1e3, patches, water, E, micro=micro, frame="rubber")["alpha"] == 0.0
    # the rupture time: the bulk film down to 2 A_m over the patch, then the micro contact (half-width
    # 5 um, pressure p / 0.5; a strip along the wave's crest, k = 4) down to h_r at that pressure
    r = so.evaluate(1e-2, patches, water, E, micro=micro, frame="rubber")
    p = patches.pressures_Pa[0]
    h_r = (2 * 41.88e-3 * 3.1e-10 ** 2 / (2 * p)) ** (1 / 3)
    t1 = 1.5 * ETA * 100e-6 ** 2 / (2 * p) / (8e-6) ** 2
    t2 = 4.0 * ETA * 5e-6 ** 2 / (2 * 2 * p) * (h_r ** -2 - (8e-6) ** -2)
    assert r["t_s_s"][0] == pytest.approx(t1 + t2, rel=1e-9)
    assert r["alpha"] == pytest.approx(float(so.patch_dry_fraction(200e-6 / 1e-2, t1 + t2, 5e-6 / r["v_d_m_s"][0])))


def test_self_affine_band_moments_are_the_integrals_of_its_power_law():
    # truth: the band's defining integrals (1/pi) int q^2 C1D dq and (1/pi) int C1D dq done numerically
    from scipy.integrate import quad

    band = so.SelfAffineBand(hurst=0.86, prefactor=4.1e-3, lambda_long_m=50e-6, lambda_short_m=0.5e-6)
    qs, q1 = 2 * math.pi / 50e-6, 2 * math.pi / 0.5e-6
    psd = lambda q: 4.1e-3 * q ** -(1 + 2 * 0.86)  # noqa: E731
    lq = lambda f: quad(lambda u: f(math.exp(u)) * math.exp(u), math.log(qs), math.log(q1), limit=200)[0]  # noqa: E731
    assert band.slope_variance() == pytest.approx(lq(lambda q: q * q * psd(q)) / math.pi, rel=1e-6)
    assert band.height_variance() == pytest.approx(lq(psd) / math.pi, rel=1e-6)
    # a constant modulus is the band's modulus, E* = E / (1 - nu^2)
    assert band.effective_modulus(1e-3, lambda f: np.full_like(np.asarray(f, float), 6e6)) == pytest.approx(8e6)


def test_persson_contact_share_limits():
    # truth: Persson's light-load limit in plane strain A/A0 = sqrt(8/pi) p / (E* s), s the profile's rms
    # slope (the Gaussian stress diffusion with <sigma^2> = (E* s / 2)^2); full contact at high pressure;
    # b = P lambda_short / 2
    band = so.SelfAffineBand(hurst=0.8, prefactor=1e-3, lambda_long_m=50e-6, lambda_short_m=2e-6)
    s = math.sqrt(band.slope_variance())
    E = 10e6
    phi, b = so.persson_contact(np.array([1e3, 1e9]), band, E)
    assert phi[0] == pytest.approx(math.sqrt(8 / math.pi) * 1e3 / (E * s), rel=1e-5)
    assert phi[1] == pytest.approx(1.0)
    assert b[0] == pytest.approx(0.5 * phi[0] * 2e-6)


def test_a_self_affine_band_keeps_its_valleys_wet_like_a_sine():
    # t_c -> inf: the dry share of the patch is the micro contact share P (the rest holds liquid, as
    # it holds air in the dry run): all of the real contact is dry, alpha = 1
    band = so.SelfAffineBand(hurst=0.8, prefactor=1e-3, lambda_long_m=50e-6, lambda_short_m=2e-6)
    water = so.Liquid("water", 1.002e-3, 0.31e-9, 1482.0, -41.88e-3)
    patches = so.PatchSet(1e-4, np.array([200e-6]), np.array([1e6]))
    E = lambda f: np.full_like(np.asarray(f, float), 7.5e6)  # noqa: E731
    out = so.evaluate(1e-9, patches, water, E, micro=band)
    phi, _ = so.persson_contact(1e6, band, 10e6)
    assert out["phi"][0] == pytest.approx(float(phi)) and out["alpha"] == pytest.approx(1.0, rel=1e-6)
    assert out["dry_share_of_patch_area"] == pytest.approx(float(phi), rel=1e-6)
    assert so.evaluate(1e3, patches, water, E, micro=band)["alpha"] < 1e-3  # t_c -> 0


def test_alpha_is_the_dry_share_of_the_real_contact_that_the_dry_adhesion_measured():
    """Eq. 114's identity: alpha = mu_adh,wet / mu_adh,dry. The dry run touches the same micro contacts
    phi_j w_j of every patch (its adhesion tau A_c carries them through the fitted tau_s), the wet run
    adds the dry share f_j of each: alpha = sum w phi f / sum w phi, not sum w phi f / sum w (which
    would count phi, and its E' stiffening, once in the dry fit and again in alpha)."""
    E = lambda f: np.full(np.shape(f), 7.5e6)  # noqa: E731  E* = 10 MPa
    micro = so.MicroScale(20e-6, 4e-6)
    p_star = math.pi * 10e6 * 4e-6 / 20e-6
    # two patches: a small one at 0.8 p* (phi = 2/pi asin(sqrt 0.8) = 0.705), a wide one at 0.1 p*
    patches = so.PatchSet(1e-3, np.array([50e-6, 400e-6]), np.array([0.8 * p_star, 0.1 * p_star]))
    water = _liquid(-41.88e-3)
    r = so.evaluate(3e-3, patches, water, E, micro=micro, frame="rubber")
    phi = 2 / math.pi * np.arcsin(np.sqrt([0.8, 0.1]))  # Westergaard, by hand
    assert r["phi"] == pytest.approx(phi, rel=1e-12)
    f = so.patch_dry_fraction(patches.widths_m / 3e-3, r["t_s_s"], 0.5 * phi * 20e-6 / r["v_d_m_s"])
    assert 0.0 < f.min() < f.max() < 1.0  # the two patches are partly dry, unequally
    w = patches.widths_m
    tau, sigma0 = 0.3e6, 0.26e6  # any shear strength: it cancels
    mu_adh_dry = tau * (w * phi).sum() / sigma0        # the dry run's real contact
    mu_adh_wet = tau * (w * phi * f).sum() / sigma0    # its dry part in the wet run
    assert r["alpha"] == pytest.approx(mu_adh_wet / mu_adh_dry, rel=1e-12)
    assert r["dry_share_of_patch_area"] == pytest.approx((w * phi * f).sum() / w.sum(), rel=1e-12)
    # one scale (phi = 1): the real contact is the patches themselves
    one = so.evaluate(3e-3, patches, water, E)
    assert one["alpha"] == pytest.approx(one["dry_share_of_patch_area"], rel=1e-12)


def test_micro_contacts_resolved_along_a_uniform_patch_are_the_residence_average():
    # truth: point 4's closed-form residence average; a uniform pressure profile resolved in N samples
    # (elapsed times (k + 1/2) dx / v) is its midpoint quadrature, exact to O(1/N^2) away from the kinks
    E = lambda f: np.full(np.shape(f), 7.5e6)  # noqa: E731
    micro = so.MicroScale(20e-6, 4e-6)
    p = 0.3 * math.pi * 10e6 * 4e-6 / 20e-6
    water = _liquid(-41.88e-3)
    flat = so.PatchSet(1e-3, np.array([200e-6]), np.array([p]))
    resolved = so.PatchSet(1e-3, np.array([200e-6]), np.array([p]), [np.full(4000, p)])
    for v in (1e-4, 0.05, 0.12):  # all dry, partly dry, nearly wet
        mean = so.evaluate(v, flat, water, E, micro=micro, frame="rubber")
        t_s = float(mean["t_s_s"][0])
        closed = float(so.patch_dry_fraction(200e-6 / v, t_s, 0.5 * float(mean["phi"][0]) * 20e-6 / mean["v_d_m_s"][0]))
        assert mean["alpha"] == pytest.approx(closed, rel=1e-12)
        assert so.evaluate(v, resolved, water, E, micro=micro, frame="rubber")["alpha"] == pytest.approx(closed, abs=1e-3)


def test_micro_contacts_resolved_along_a_patch_take_the_local_pressure_and_the_elapsed_time():
    # truth by hand: a patch whose leading half carries 0.1 p* and trailing half 0.6 p*; each half's
    # micro contacts (Westergaard phi, b), rupture time t_1 (bulk, patch mean pressure) + t_2 (strip,
    # local pressure / phi, h_r at it) written out here; a sample is dry once its elapsed time exceeds
    # its t_s (v_d ~ 100 m/s crosses b at once); alpha = sum phi dry / sum phi over the samples
    E = lambda f: np.full(np.shape(f), 7.5e6)  # noqa: E731
    lam, A, E_star = 20e-6, 4e-6, 10e6
    p_star = math.pi * E_star * A / lam
    n, w, v = 200, 400e-6, 0.035  # t_c = 11.4 ms: t_s = 1.4 ms (leading half), 8.4 ms (trailing half)
    prof = np.r_[np.full(n // 2, 0.1 * p_star), np.full(n // 2, 0.6 * p_star)]
    patches = so.PatchSet(1e-3, np.array([w]), np.array([prof.mean()]), [prof])
    water = _liquid(-41.88e-3)
    r = so.evaluate(v, patches, water, E, micro=so.MicroScale(lam, A), frame="rubber")
    S, a_m = 41.88e-3, 3.1e-10
    t1 = 1.5 * ETA * (w / 2) ** 2 / (2 * prof.mean()) / (2 * A) ** 2
    elapsed = (np.arange(n) + 0.5) * w / n / v
    num = den = 0.0
    for k, pk in enumerate(prof):
        phi = 2 / math.pi * math.asin(math.sqrt(pk / p_star))
        b, pl = 0.5 * phi * lam, pk / phi
        h_r = (2 * S * a_m ** 2 / pl) ** (1 / 3)
        t2 = 4.0 * ETA * b ** 2 / (2 * pl) * (h_r ** -2 - (2 * A) ** -2)
        num += phi * (elapsed[k] > t1 + t2)
        den += phi
    assert 0.2 < num / den < 0.9  # some samples still wet: the test sees the local times
    assert r["alpha"] == pytest.approx(num / den, abs=2e-3)
    assert r["phi"][0] == pytest.approx(den / n, rel=1e-9)
    assert r["dry_share_of_patch_area"] == pytest.approx(num / n, abs=2e-3)


def test_contact_patch_profiles_follow_the_field_in_the_rubber_direction():
    x = np.arange(12) * 1e-6
    p = np.array([0, 1, 2, 3, 0, 0, 5, 6, 0, 0, 0, 7.0]) * 1e6  # the last patch wraps round the period
    w, pm, prof = so.contact_patches(x, p, profiles=True)
    assert [list(q / 1e6) for q in prof] == [[1, 2, 3], [5, 6], [7]]
    assert w == pytest.approx([3e-6, 2e-6, 1e-6]) and pm == pytest.approx([2e6, 5.5e6, 7e6])


def test_work_of_separation_under_the_liquid_scales_the_dry_share():
    """Point 8: alpha = (W_wet / W_dry) f with W_wet = -S. Truths: the definition written out
    (-S / W_dry), its limits (S >= 0 gives 0 whatever f; a ratio of 1 is the model without it)."""
    assert so.work_of_separation_ratio(-41.88e-3, 87.5e-3) == pytest.approx(41.88 / 87.5, rel=1e-15)
    assert so.work_of_separation_ratio(+3e-3, 87.5e-3) == 0.0  # the liquid opens the contact by itself
    assert so.work_of_separation_ratio(0.0, 87.5e-3) == 0.0
    with pytest.raises(InputError, match="dry work of adhesion"):
        so.work_of_separation_ratio(-41.88e-3, 0.0)
    with pytest.raises(InputError, match="undetermined"):
        so.work_of_separation_ratio(float("nan"), 87.5e-3)
    E = lambda f: np.full(np.shape(f), 8e6)  # noqa: E731
    plain = so.evaluate(1e-3, PATCHES, _liquid(-41.88e-3), E)
    one = so.evaluate(1e-3, PATCHES, so.Liquid("test", ETA, 3.1e-10, 1482.0, -41.88e-3, work_ratio=1.0), E)
    assert one["alpha"] == plain["alpha"] == plain["dry_share"] > 0.0
    ratio = 41.88 / 87.5
    scaled = so.evaluate(1e-3, PATCHES, so.Liquid("test", ETA, 3.1e-10, 1482.0, -41.88e-3, work_ratio=ratio), E)
    assert scaled["dry_share"] == plain["dry_share"]  # the drainage does not know W
    assert scaled["alpha"] == pytest.approx(ratio * plain["dry_share"], rel=1e-15)
    # t_c -> inf: every real contact dry, alpha = the ratio itself
    slow = so.evaluate(1e-12, PATCHES, so.Liquid("test", ETA, 3.1e-10, 1482.0, -41.88e-3, work_ratio=ratio), E)
    assert slow["alpha"] == pytest.approx(ratio, rel=1e-6)
    curve = so.alpha_curve([1e-3], [PATCHES], so.Liquid("t", ETA, 3.1e-10, 1482.0, -41.88e-3, work_ratio=ratio), E)
    row = curve["points"][0]
    assert row["work_ratio"] == ratio and row["alpha_predicted"] == pytest.approx(ratio * row["dry_share"], rel=1e-15)


# --- crests fixed in the substrate frame (docstring point 10) ---------------------------------------


def _slider_load(h_out: float, K: float, L: float, v: float, eta: float, n: int = 801) -> float:
    """Load per width of Reynolds' plane slider (rigid crest inclined from h_out K at the inlet to
    h_out at the outlet, the other surface sliding at v), by a finite-difference solve of the steady
    Reynolds equation d/dx (h^3 p') = 6 eta v h' with p = 0 at both ends: an independent check of the
    crest's film, not the module's formula."""
    from scipy.linalg import solve_banded

    x = np.linspace(0.0, L, n)
    h = h_out * (K - (K - 1.0) * x / L)
    dx = x[1] - x[0]
    hm = (0.5 * (h[1:] + h[:-1])) ** 3  # h^3 at the cell faces
    bands = np.zeros((3, n - 2))
    bands[1] = -(hm[:-1] + hm[1:])
    bands[0, 1:] = hm[1:-1]
    bands[2, :-1] = hm[1:-1]
    p = np.r_[0.0, solve_banded((1, 1), bands, 6.0 * eta * v * (h[2:] - h[:-2]) / 2.0 * dx), 0.0]
    return float(np.sum(0.5 * (p[1:] + p[:-1])) * dx)


def test_crest_film_scales_as_the_steady_reynolds_slider_and_lies_within_its_prefactor():
    # truth: the steady Reynolds equation of a rigid plane crest (the slider bearing) solved numerically:
    # at the mean pressure p its outlet film is C sqrt(eta v L / p), C = 0.40 at the best inclination
    # (K = h_in / h_out ~ 2.2, the closed form's optimum); the crest's passage film sqrt(eta v L / (4 p))
    # (C = 0.5) has the same law in eta, v, L and p and is 1.25 times that best rigid slider film
    L, v, eta = 6e-6, 1e-3, 1e-3
    K = np.linspace(1.5, 3.5, 21)
    load = np.array([_slider_load(1e-9, k, L, v, eta) for k in K])  # h_out = 1 nm
    best = float(load.max())  # the highest load a 1 nm outlet carries (the optimum inclination)
    assert 2.0 < K[int(load.argmax())] < 2.4
    p = best / L  # the crest's mean pressure
    C_slider = 1e-9 / math.sqrt(eta * v * L / p)
    assert C_slider == pytest.approx(0.400, abs=0.005)
    for scale in (1.0, 10.0, 100.0):  # the same law at other speeds, lengths and pressures
        h = so.crest_film_thickness(math.inf, p * scale, eta, 0.5 * L * scale, v * scale)
        assert h / math.sqrt(eta * v * scale * L * scale / (p * scale)) == pytest.approx(0.5, rel=1e-9)
    assert so.crest_film_thickness(math.inf, p, eta, 0.5 * L, v) / 1e-9 == pytest.approx(0.5 / C_slider, rel=0.02)
    # passage time: the film crosses 2 b at the liquid's mean speed v / 2
    assert so.crest_passage_time(3e-6, 0.01) == pytest.approx(6e-6 / (0.01 / 2), rel=1e-12)


def test_crest_dry_share_limits_and_the_dewetting_front_against_the_incoming_rubber():
    b, v = 2e-6, 1e-3
    t_pass = 4 * b / v
    # ruptured within the passage and the front faster than the rubber: the crest stays dry
    assert so.crest_dry_fraction(v, 0.5 * t_pass, b, 10 * v) == 1.0
    # not ruptured within the passage: wet, whatever v_d
    assert so.crest_dry_fraction(v, 1.01 * t_pass, b, 1e6) == 0.0
    # v_d < v: no dry spot persists; only each passage's transient dry patch counts, below the share of
    # the crest past the rupture point (1 - t_s / t_pass) and, for a slow front, the residence mean of
    # a rim grown at v_d (growth time b / v_d > the time left: u^3 / (3 t_g^2 t_c))
    u, t_g = 0.5 * t_pass, b / (0.01 * v)
    slow = so.crest_dry_fraction(v, 0.5 * t_pass, b, 0.01 * v)
    assert slow < 0.5
    assert slow == pytest.approx(u ** 3 / (3 * t_g ** 2 * t_pass), rel=1e-9)


def test_crests_on_the_substrate_rupture_below_the_closed_form_speed_and_dry_the_drained_share():
    # truth by hand: a uniform patch on the 20 um / 4 um sine at p* / 2: micro contacts of half-width
    # b = 5 um at 2 p; the film leaving a crest is sqrt(eta v 2 b / (4 p_loc)) (from a flooded valley), so
    # it reaches h_r = (2 |S| a_m^2 / p_loc)^(1/3) within the passage below v_c = 2 p_loc h_r^2 / (eta b)
    # (the valley's 8 um start film moves it by 1e-6); there every crest is dry (v_d ~ 100 m/s >> v)
    # and alpha is the drained share (t_c -> inf: the drained fraction), above it none
    E = lambda f: np.full(np.shape(f), 7.5e6)  # noqa: E731  E* = 10 MPa
    micro = so.MicroScale(20e-6, 4e-6)
    p = 0.5 * math.pi * 10e6 * 4e-6 / 20e-6
    patches = so.PatchSet(1e-3, np.array([200e-6]), np.array([p]))
    water = _liquid(-41.88e-3)
    p_loc, b = 2 * p, 5e-6
    h_r = (2 * 41.88e-3 * 3.1e-10 ** 2 / p_loc) ** (1 / 3)
    v_c = 2 * p_loc * h_r ** 2 / (ETA * b)
    assert so.evaluate(0.97 * v_c, patches, water, E, micro=micro)["alpha"] == 1.0
    assert so.evaluate(1.03 * v_c, patches, water, E, micro=micro)["alpha"] == 0.0
    drained = lambda v, patches, E_band: np.full(patches.widths_m.size, 0.7)  # noqa: E731
    assert so.evaluate(1e-9, patches, water, E, micro=micro, drainage=drained)["alpha"] == pytest.approx(0.7)
    # the moving frame (crests travelling with the rubber over the whole patch) breaks the film at
    # faster speeds: it squeezes for the patch's 200 um / v (less the bulk's t_1), not a crest's 4 b / v
    assert so.evaluate(3 * v_c, patches, water, E, micro=micro, frame="rubber")["alpha"] > 0.5
    with pytest.raises(InputError, match="frame"):
        so.evaluate(v_c, patches, water, E, micro=micro, frame="lab")
