"""Wet grip: the dry-patch fraction alpha of a lubricated rubber contact, measured and predicted.

Measured (thesis Eq. 114, physics.md section 5):

    alpha(v) = mu_adh,wet / mu_adh,dry = (mu_wet(v) - mu_hys(v)) / mu_adh,dry(v),    0 <= alpha <= 1

and the wet prediction mu_wet(v) = mu_hys(v) + alpha(v) mu_adh,dry(v) (Eq. 106).

Predicted (``predicted_alpha``): a nucleation-and-growth model of the dry patches, built on the
dewetting picture the thesis uses (section 4.5.2, Eq. 113, after Brochard-Wyart & de Gennes,
J. Phys.: Condens. Matter 6 (1994) A9, and Martin & Buguin / Persson's squeeze-out arguments):

1. A lubricant film between rubber and substrate with spreading coefficient S < 0 is unstable: dry
   patches nucleate in the asperity contacts and their rims run outwards at the dewetting speed
   v_d = S^2 / (h_min eta E') (Eq. 113; from the ``dewetting`` analysis).
2. A piece of asperity contact lives for the contact time t_c = L_c / v (L_c the length of contact
   the rubber slides through while touching one asperity: the contact patch width, A_c/A0 times
   the wavelength, by default), after which the film is rebuilt in front of the next asperity.
3. To dry the contact patch a rim has to run a distance l_d (default the same L_c: the patch is
   dewetted by rims from its edges and centre, across its width), which takes t_d = l_d / v_d.
4. Nuclei appear at random, uniformly in time over the patch (a Poisson process), so the dried
   fraction after t_c is the Avrami / Johnson-Mehl-Kolmogorov fraction for one-dimensional growth,
   1 - exp(-t_c / t_d), times the largest fraction that can dry, alpha_max (the rest stays
   flooded: lubricant trapped in the valleys of the micro roughness; 1 by default, a property of
   rubber, substrate and lubricant that one measured wet run calibrates):

       alpha = alpha_max (1 - exp(-t_c / t_d)),   t_c / t_d = (L_c / l_d) (v_d / v)   for S < 0
       alpha = 0                                                                      for S >= 0

Consequences, which the tests check: S >= 0 (complete wetting, v_d = 0) gives alpha = 0; alpha
stays within [0, alpha_max] within [0, 1]; alpha falls monotonically as the contact time gets
shorter than the dewetting time (t_c/t_d -> 0: alpha ~ alpha_max t_c / t_d) and reaches
alpha_max when the contact outlives it (the thesis' "falling at high speed", 0.10-0.35 for water).

Assumptions: isothermal, the film thickness and E' those of the dewetting analysis at the same
speed, no hydrodynamic (viscous) friction of the film (the thesis' tribometer conditions), the dry
patches carry the dry adhesion per area (tau_s of Eq. 40), the dried fraction multiplies the real
contact area of the dry hysteresis solution (the lubricant does not change the deformation).
"""

from __future__ import annotations

import numpy as np

from labfric.errors import InputError

MODEL_NAME = "dewetting nucleation-growth: alpha = alpha_max (1 - exp(-t_c/t_d)), t_c = L_c/v, t_d = l_d/v_d"
MODEL_SOURCE = ("thesis section 4.5.2 (Eqs. 113, 114); Brochard-Wyart & de Gennes, J. Phys.: Condens. "
                "Matter 6 (1994) A9 (dewetting between rubber and solid); Avrami kinetics of the dried fraction")


def measured_alpha(mu_wet, mu_hys, mu_adh_dry):
    """alpha = (mu_wet - mu_hys) / mu_adh,dry per point (Eq. 114) and a flag per point where it falls
    outside [0, 1] (kept as computed, not clipped). mu_adh_dry must be > 0."""
    mu_wet = np.asarray(mu_wet, float)
    mu_hys = np.asarray(mu_hys, float)
    mu_adh_dry = np.asarray(mu_adh_dry, float)
    if np.any(~(mu_adh_dry > 0)):
        raise InputError("wet adhesion: the dry adhesion friction must be > 0 at every speed of the wet run")
    alpha = (mu_wet - mu_hys) / mu_adh_dry
    return alpha, (alpha < 0.0) | (alpha > 1.0)


def contact_to_dewetting_time(v, v_d, contact_length=None, dewetting_length=None):
    """t_c / t_d = (L_c / v) / (l_d / v_d); with both lengths None (or equal) it is v_d / v."""
    v = np.asarray(v, float)
    v_d = np.asarray(v_d, float)
    if np.any(~(v > 0)):
        raise InputError("wet adhesion: sliding speeds must be > 0")
    if np.any(v_d < 0) or np.any(~np.isfinite(v_d)):
        raise InputError("wet adhesion: dewetting speeds must be finite and >= 0")
    ratio = 1.0
    if contact_length is not None or dewetting_length is not None:
        if contact_length is None or dewetting_length is None or not (contact_length > 0 and dewetting_length > 0):
            raise InputError("wet adhesion: give both contact_length and dewetting_length (> 0 m), or neither")
        ratio = float(contact_length) / float(dewetting_length)
    return ratio * v_d / v


def predicted_alpha(v, spreading_coefficient, v_d, alpha_max: float = 1.0, contact_length=None,
                    dewetting_length=None):
    """The predictive dry-patch fraction (see the module docstring): ``spreading_coefficient`` S
    (any unit; only its sign is used here, its size is in v_d), ``v_d`` the dewetting speed (m/s)
    at each sliding speed ``v`` (m/s)."""
    if not 0.0 <= alpha_max <= 1.0:
        raise InputError(f"wet adhesion: alpha_max must lie in [0, 1], got {alpha_max}")
    v = np.asarray(v, float)
    if spreading_coefficient is None or not np.isfinite(spreading_coefficient):
        raise InputError("wet adhesion: the spreading coefficient is unknown")
    if spreading_coefficient >= 0.0:
        return np.zeros(v.shape)  # complete wetting: the film never breaks
    x = contact_to_dewetting_time(v, np.broadcast_to(np.asarray(v_d, float), v.shape), contact_length,
                                  dewetting_length)
    return alpha_max * -np.expm1(-x)
