"""wet_adhesion: alpha recovered from synthetic wet/dry pairs (Eq. 114), points outside [0, 1]
flagged and kept, and the limits of the predictive model."""

from __future__ import annotations

import numpy as np
import pytest

from labfric.analysis import Inputs, Result
from labfric.errors import InputError
from labfric.models.wet_grip import contact_to_dewetting_time, measured_alpha, predicted_alpha

V = np.logspace(-4, -1, 7)


def test_measured_alpha_from_synthetic_pairs():
    mu_hys = 0.03 + 0.02 * np.log10(V / 1e-4)
    mu_adh = 1.2 - 0.1 * np.log10(V / 1e-4)
    alpha_true = 0.35 * np.exp(-V / 0.01)
    alpha, flagged = measured_alpha(mu_hys + alpha_true * mu_adh, mu_hys, mu_adh)
    assert np.allclose(alpha, alpha_true, rtol=1e-12, atol=1e-15)
    assert not flagged.any()


def test_alpha_outside_zero_one_is_flagged_not_clipped():
    alpha, flagged = measured_alpha([0.02, 0.5, 1.5], [0.03, 0.03, 0.03], [1.0, 1.0, 1.0])
    assert alpha == pytest.approx([-0.01, 0.47, 1.47])
    assert flagged.tolist() == [True, False, True]
    with pytest.raises(InputError, match="dry adhesion friction must be > 0"):
        measured_alpha([0.5], [0.03], [0.0])


def test_complete_wetting_gives_no_dry_patches():
    assert np.all(predicted_alpha(V, 0.0, 5.0) == 0.0)
    assert np.all(predicted_alpha(V, 12.0, 5.0, alpha_max=1.0) == 0.0)


def test_predicted_alpha_stays_in_bounds_and_falls_with_shorter_contact():
    v = np.logspace(-6, 3, 200)
    a = predicted_alpha(v, -40.0, 0.02, alpha_max=0.35)
    assert np.all(a >= 0.0) and np.all(a <= 0.35)
    assert np.all(np.diff(a) <= 0)          # faster sliding: shorter contact, fewer dry patches
    below = a < 0.35 * (1 - 1e-9)           # strictly once the contact is no longer long enough
    assert below.sum() > 100 and np.all(np.diff(a[below]) < 0)
    # contact much longer than the dewetting time: alpha_max; much shorter: alpha_max t_c / t_d
    assert a[0] == pytest.approx(0.35, rel=1e-12)
    assert a[-1] == pytest.approx(0.35 * 0.02 / 1e3, rel=1e-4)
    # the dewetting speed enters only through t_c / t_d = (L_c / l_d) (v_d / v)
    assert contact_to_dewetting_time(0.1, 0.02, 2e-4, 1e-4) == pytest.approx(0.4)
    with pytest.raises(InputError, match="alpha_max"):
        predicted_alpha(V, -1.0, 0.02, alpha_max=1.2)


def _adhesion_result():
    grid = [{"speed_m_s": float(v), "mu_hys": 0.05, "mu_adh": 1.0, "mu_adh_std": 0.01, "mu_hys_error": 0.0,
             "contact_area_fraction": 0.1} for v in np.logspace(-4, -1, 13)]
    return Result(data={"grid": grid, "condition": "dry"}, info={"step": "adhesion"})


def _wet(condition, mu):
    return Result(data={"summary": [{"speed_m_s": float(v), "mu": float(m), "mu_std": 0.01} for v, m in zip(V, mu)]},
                  info={"step": f"friction_{condition}", "condition": condition})


def _run(results, **params):
    from labfric.plugins.wet_adhesion import ANALYSIS

    return ANALYSIS.function(Inputs(results=results), ANALYSIS.resolve_parameters(params))


def test_plugin_measured_and_predicted_side_by_side():
    alpha_true = 0.3 * np.ones(len(V))
    spreading = Result(data={"spreading_coefficient_mN_m": {"water": -41.9, "water+soap5%": -19.0}})
    dewetting = Result(data={"speeds_m_s": list(np.logspace(-4, -1, 4)),
                             "dewetting_speed_m_s": {"water": [5e3, 1e3, 2e2, 50.0]}})
    r = _run({"adhesion": _adhesion_result(), "friction_curve": _wet("water", 0.05 + alpha_true),
              "spreading": spreading, "dewetting": dewetting}, alpha_max=0.3)
    rows = r.data["alpha"]
    assert [p["alpha_measured"] for p in rows] == pytest.approx(list(alpha_true), rel=1e-12)
    # v_d / v >= 500 here: the model saturates at alpha_max within 1e-200
    assert [p["alpha_predicted"] for p in rows] == pytest.approx([0.3] * len(V), rel=1e-12)
    assert r.data["spreading_coefficient_mN_m"] == -41.9 and not r.data["hysteresis_only"]


def test_plugin_soap_is_pure_hysteresis_and_out_of_range_is_warned():
    r = _run({"adhesion": _adhesion_result(), "friction_curve": _wet("soap", np.full(len(V), 0.045))})
    assert r.data["hysteresis_only"]
    assert all(p["alpha_predicted"] == 0.0 for p in r.data["alpha"])
    assert all(p["out_of_range"] for p in r.data["alpha"])
    assert all(p["alpha_measured"] == pytest.approx(-0.005) for p in r.data["alpha"])
    assert any("outside [0, 1]" in w for w in r.warnings)


def test_plugin_same_condition_as_the_dry_fit_is_refused():
    with pytest.raises(InputError, match="same condition"):
        _run({"adhesion": _adhesion_result(), "friction_curve": _wet("dry", np.full(len(V), 1.0))})
