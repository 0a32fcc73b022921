"""The independent hysteresis reference of the demo's prediction truth
(``labfric.samplegen.hysteresis_truth``): against Hunter's closed form for an SLS, against the
geometry numbers the thesis documents, and (slow) the constants ``tribometer.py`` stores,
recomputed at their stated resolution."""

from __future__ import annotations

import math

import numpy as np
import pytest

from labfric.samplegen import hysteresis_truth as ref


def test_march_matches_hunters_closed_form_for_a_standard_linear_solid():
    """Rigid cylinders (R = 1 mm) 80 relaxed Hertz half-widths a0 apart sliding at v tau / a0 = 0.5
    over an SLS half-space (G_inf = 1 MPa, G_1 = 2 MPa, tau = 1 s): the march from rest gives Hunter's
    (1961) steady mu. The periodic neighbours lower mu (measured on 512 points per 20 a0: -1.4 %;
    per 40 a0: -0.43 %, on 256 points -0.58 %); here 80 a0 on 512 points (6.4 per a0): -0.37 %,
    1 % allowed."""
    from labfric.contact.analytic import StandardLinearSolid, hunter_solution

    g_inf, g_1, tau = 1.0e6, 2.0e6, 1.0
    sls = StandardLinearSolid.from_shear(g_inf, g_1, tau)
    radius, a0 = 1e-3, 50e-6
    load = a0 ** 2 * math.pi * sls.E_relaxed_Pa / (4 * radius)
    period, n = 80 * a0, 512
    x = np.arange(n) * (period / n)
    s = np.mod(x + period / 2, period) - period / 2
    material = {"G0_Pa": g_inf + g_1, "g": np.array([g_1 / (g_inf + g_1)]), "tau_s": np.array([tau]),
                "g_inf": g_inf / (g_inf + g_1)}
    speed = 0.5 * a0 / tau
    got = ref.march(-s ** 2 / (2 * radius), -s / radius, period, material, speed, pressure=load / period, height=None)
    want = hunter_solution(sls, radius, load, speed)
    assert got["converged"]
    assert want.mu > 0.01
    assert got["mu"] == pytest.approx(want.mu, rel=0.01)


def test_multi_indenter_geometry_is_the_documented_one():
    """Thesis 4.3.2 via substrates.py's documentation: the 210 um arc meets the 2 mm sine at
    x_t = 180.5 um and its top is 54 um below the sine's amplitude."""
    x, z, slope, period = ref.multi_indenter(1 << 14)
    assert period == 2e-3
    assert z.max() == pytest.approx(1e-3 - 54e-6, abs=0.5e-6)
    assert z.min() == pytest.approx(-1e-3, rel=1e-9)
    # the crest's curvature is 1/R
    dx = x[1]
    curvature = -(z[2] - 2 * z[1] + z[0]) / dx ** 2
    assert curvature == pytest.approx(1 / 210e-6, rel=1e-3)
    # where the arc ends, the slope is continuous and the sine's
    tangent = np.flatnonzero(np.abs(np.diff(slope)) > 0.01)
    assert tangent.size == 0
    assert abs(slope).max() == pytest.approx(math.pi, rel=1e-3)


def test_granite_is_the_profilometers_profile():
    """The band-limited resampling reproduces the generated samples exactly (4096 points) and
    between them on a finer grid."""
    import zlib

    from labfric.samplegen import SEED, profilometer

    _, z0 = profilometer.profile(np.random.default_rng([SEED, zlib.crc32(b"profilometer")]))
    _, z, slope, length = ref.granite(4096)
    assert length == pytest.approx(0.1024)
    assert np.abs(z - z0).max() < 1e-12 * np.abs(z0).max() + 1e-18
    _, z2, slope2, _ = ref.granite(8192)
    assert np.abs(z2[::2] - z0).max() < 1e-9 * np.abs(z0).max()
    # slope: the spectral derivative integrates back to the heights' differences
    assert np.trapezoid(slope2[:4097], dx=length / 8192) == pytest.approx(z2[4096] - z2[0], abs=1e-3 * np.ptp(z0))


def test_layer_factor_limits():
    """S -> 1 for a thick layer (half-space), S -> 2 s^3 / 3 for a thin one (squeeze flow,
    C = k^2 h^3 / (3 G))."""
    assert ref.layer_factor(np.array([30.0]))[0] == 1.0
    assert ref.layer_factor(np.array([10.0]))[0] == pytest.approx(1.0, rel=2e-6)
    s = 1e-2
    assert ref.layer_factor(np.array([s]))[0] == pytest.approx(2 * s ** 3 / 3, rel=1e-3)


def test_elastic_contact_full_contact_is_the_linear_solution():
    """A shallow sine in full contact: p = p0 + (M/2) k A cos k x on a half-space (M = 4 G)."""
    n, period, amplitude, modulus = 256, 1e-3, 1e-7, 4e6
    k = 2 * math.pi / period
    x = np.arange(n) * period / n
    z = amplitude * np.cos(k * x)
    p0 = 2.0 * modulus / 2 * k * amplitude
    p = ref.elastic_contact(ref.unit_compliance(n, period, None) / modulus, z, p0)
    assert np.abs(p - (p0 + modulus / 2 * k * amplitude * np.cos(k * x))).max() < 1e-6 * p0


@pytest.mark.slow
@pytest.mark.parametrize("index", [3])
def test_tribometer_multi_indenter_truth_is_this_reference_at_its_resolution(index):
    """Recompute the multi-indenter constants that tribometer.py stores, at its stated resolution
    (1024 points; 40-60 s per speed on a quiet core): the suite recomputes the 0.1 m/s one (the speed
    the heating and wet targets read); ``index`` in range(4) recomputes them all (4 min of CPU)."""
    from labfric.samplegen import tribometer as truth

    t = truth.HYSTERESIS_TRUTH["multi_indenter"]
    assert t["method"].startswith("labfric.samplegen.hysteresis_truth")
    _, z, slope, period = ref.multi_indenter(t["points"])
    got = ref.march(z, slope, period, ref.thesis_material(), t["speeds_m_s"][index])
    assert got["converged"]
    assert got["mu"] == pytest.approx(t["mu_hys"][index], rel=1e-6)
    assert got["contact_fraction"] == pytest.approx(t["contact_area_fraction"][index], rel=1e-6)
