"""The steady-sliding hysteresis reference of the granite's prediction truth
(``labfric.samplegen.hysteresis_steady_truth``): against closed forms (the modulus' limits, a sine
in full contact, Hunter's SLS cylinder), against the time march's multi-indenter values
(``HYSTERESIS_TRUTH["multi_indenter"]``, an independent method) and the granite's reading of the
profile file; (slow) the granite constant ``tribometer.py`` stores, recomputed at its resolution."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from labfric.samplegen import hysteresis_steady_truth as ref

SAMPLE_DATA = Path(__file__).resolve().parents[2] / "sample_data"


def sls(g_inf=1.0e6, g_1=2.0e6, tau=1.0) -> dict:
    return {"G0_Pa": g_inf + g_1, "g": np.array([g_1 / (g_inf + g_1)]), "tau_s": np.array([tau]),
            "g_inf": g_inf / (g_inf + g_1)}


def test_plane_strain_modulus_of_a_standard_linear_solid():
    """M* = 4 (G_inf + G_1 i w tau / (1 + i w tau)): 4 G_inf at rest, 4 (G_inf + G_1) glassy, the
    loss peak G_1 / 2 at w tau = 1 and M*(-w) = conj M*(w)."""
    m = ref.plane_strain_modulus(sls(), np.array([0.0, 1.0, -1.0, 1e9]))
    assert m[0] == pytest.approx(4e6)
    assert m[1] == pytest.approx(4 * (1e6 + 1e6 + 1e6j))
    assert m[2] == pytest.approx(np.conj(m[1]))
    assert m[3].real == pytest.approx(12e6, rel=1e-8)


@pytest.mark.parametrize("height", [None, 1e-3])
def test_sine_in_full_contact_is_the_linear_viscoelastic_solution(height):
    """A shallow sine z = a cos kx pressed into full contact: p_k = M*(k v) z_k / c_k exactly, so
    mu = a^2 k M''(k v) / (2 c_k) with c_k = 2 S(k h) / k (the layer factor of Carbone &
    Mangialardi 2008, evaluated here from its closed form)."""
    n, period, a, v = 64, 1e-3, 2e-7, 1e-3
    k = 2 * math.pi / period
    x = np.arange(n) * period / n
    material = sls()
    M = ref.plane_strain_modulus(material, np.array(k * v))
    s = k * height if height else None
    c = 2.0 / k * (1.0 if s is None else (math.sinh(2 * s) - 2 * s) / (math.cosh(2 * s) + 2 * s * s + 1))
    p0 = 3.0 * a * abs(M) / c  # the pressure's swing a |M*| / c stays below p0: full contact
    got = ref.steady_sliding(a * np.cos(k * x), -a * k * np.sin(k * x), period, material, v, p0, height)
    assert got["converged"] and got["contact_fraction"] == 1.0
    want = a * a * k * M.imag / (2 * c) / p0
    assert got["mu"] == pytest.approx(want, rel=1e-9)
    assert got["mu_energy"] == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize("speed_factor, period_a0, points", [(0.1, 80, 2048), (0.5, 160, 2048)])
def test_steady_sliding_matches_hunters_closed_form(speed_factor, period_a0, points):
    """Rigid cylinders (R = 1 mm) sliding over an SLS half-space (G_inf = 1 MPa, G_1 = 2 MPa,
    tau = 1 s) at v tau / a0 = 0.1 and 0.5, a0 the relaxed Hertz half-width: Hunter's (1961) steady mu.
    The periodic neighbours period_a0 * a0 apart change it (measured at 0.5 on 2048 points: -3 % at
    40 a0, -0.13 % at 80 a0, +0.07 % at 160 a0; at 0.1 on 80 a0: +0.09 %); 0.5 % allowed."""
    from labfric.contact.analytic import StandardLinearSolid, hunter_solution

    solid = StandardLinearSolid.from_shear(1.0e6, 2.0e6, 1.0)
    radius, a0 = 1e-3, 50e-6
    load = a0 ** 2 * math.pi * solid.E_relaxed_Pa / (4 * radius)
    period = period_a0 * a0
    x = np.arange(points) * (period / points)
    s = np.mod(x + period / 2, period) - period / 2
    speed = speed_factor * a0 / 1.0
    got = ref.steady_sliding(-s ** 2 / (2 * radius), -s / radius, period, sls(), speed,
                             pressure=load / period, height=None)
    want = hunter_solution(solid, radius, load, speed)
    assert got["converged"]
    assert want.mu > 0.005
    assert got["mu"] == pytest.approx(want.mu, rel=0.005)
    assert got["mu_energy"] == pytest.approx(want.mu, rel=0.005)


@pytest.mark.parametrize("index, points", [(0, 2048), (1, 2048), (2, 1024), (3, 1024)])
def test_steady_sliding_agrees_with_the_time_march_on_the_multi_indenter(index, points):
    """The time march from rest (``hysteresis_truth``, another formulation and solver loop) stored
    mu and A_c/A0 on 1024 points with error estimates of 0.16-0.30 % (mu) and 0-1.7 % (area); the
    steady solution (converged to 0.01 % by 2048 points: 0.028865, 0.033666, 0.049408, 0.088951 at
    8192) agrees within them: 0.07, 0.03, 0.06, 0.12 %."""
    from labfric.samplegen.tribometer import HYSTERESIS_TRUTH

    t = HYSTERESIS_TRUTH["multi_indenter"]
    _, z, slope, period = ref.multi_indenter(points)
    got = ref.steady_sliding(z, slope, period, ref.thesis_material(), t["speeds_m_s"][index])
    assert got["converged"]
    assert got["mu"] == pytest.approx(t["mu_hys"][index], rel=t["mu_error_estimate"][index])
    area_tol = max(t["area_error_estimate"][index], 1.0 / (t["points"] * t["contact_area_fraction"][index]))
    assert got["contact_fraction"] == pytest.approx(t["contact_area_fraction"][index], rel=area_tol)


def test_granite_is_the_profile_file_as_the_step_reads_it():
    """The heights are the Gwyddion export's, digit for digit; one period is 4095 samples
    (102.375 mm, the last sample closes it after the end-point line); the band-limited grid of
    2 x 4095 points passes through every detrended sample."""
    path = SAMPLE_DATA / "profilometer_gwyddion.txt"
    if not path.exists():
        pytest.skip(f"{path} absent (run python -m labfric.samplegen sample_data)")
    lines = path.read_text(encoding="utf-8").splitlines()
    assert "# Width: 102.400 mm" in lines
    in_file = np.array([float(s) for s in lines if s and not s.startswith("#")])
    heights, spacing = ref.granite_heights()
    assert np.array_equal(heights, in_file)
    assert spacing == pytest.approx(25e-6, rel=1e-12)
    _, z, slope, period = ref.granite_as_step(2 * 4095)
    assert period == pytest.approx(0.102375, rel=1e-12)
    line = heights[0] + (heights[-1] - heights[0]) * np.arange(4096) / 4095
    detrended = (heights - line)[:-1]
    assert np.abs(z[::2] - (detrended - detrended.mean())).max() < 1e-9 * np.ptp(heights)
    # the slope is the derivative of the same interpolant: it integrates back to the height change
    assert np.trapezoid(slope[:4096], dx=period / 8190) == pytest.approx(z[4095] - z[0], abs=1e-3 * np.ptp(z))


def test_richardson_estimate():
    """Geometric convergence at order 2 (differences 4e-3, 1e-3): the tail is 1e-3 / 3."""
    estimate, kind = ref.richardson([1.0, 1.004, 1.005])
    assert kind == "richardson"
    assert estimate == pytest.approx(1e-3 / 3 / 1.005)
    estimate, kind = ref.richardson([1.0, 1.004, 1.0])
    assert kind == "rungs" and estimate == pytest.approx(0.004)


def test_stored_granite_truth_is_this_reference_converged():
    """``HYSTERESIS_TRUTH["granite"]`` is this module's finest rung, and its error estimate (the
    Richardson tail of the stored ladder, at least the gap to the dissipation's mu) is the one the
    stored rungs give and below 0.5 % at every speed."""
    from labfric.samplegen.tribometer import HYSTERESIS_TRUTH

    t = HYSTERESIS_TRUTH["granite"]
    assert t["method"].startswith("labfric.samplegen.hysteresis_steady_truth")
    assert t["grids"][-1] == t["points"]
    assert all(b == 2 * a for a, b in zip(t["grids"], t["grids"][1:]))
    for i in range(len(t["speeds_m_s"])):
        mus = t["mu_per_grid"][i]
        assert t["mu_hys"][i] == mus[-1]
        assert t["contact_area_fraction"][i] == t["area_per_grid"][i][-1]
        tail, _ = ref.richardson(mus)
        gap = abs(mus[-1] - t["mu_hys_energy"][i]) / mus[-1]
        assert t["mu_error_estimate"][i] == pytest.approx(max(tail, gap), rel=1e-4)
        assert t["mu_error_estimate"][i] < 0.005


@pytest.mark.slow
@pytest.mark.parametrize("index", [1])
def test_tribometer_granite_truth_rung_is_recomputed(index):
    """Recompute the coarsest stored rung of the granite ladder at ``index`` (16384 points, a few
    seconds; the finer rungs take 0.5-10 min each: ``ladder("granite", ...)``)."""
    from labfric.samplegen.tribometer import HYSTERESIS_TRUTH

    t = HYSTERESIS_TRUTH["granite"]
    _, z, slope, period = ref.granite_as_step(t["grids"][0])
    got = ref.steady_sliding(z, slope, period, ref.thesis_material(), t["speeds_m_s"][index])
    assert got["converged"]
    assert got["mu"] == pytest.approx(t["mu_per_grid"][index][0], rel=1e-6)
    assert got["contact_fraction"] == pytest.approx(t["area_per_grid"][index][0], rel=1e-6)
