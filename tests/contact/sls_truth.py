"""The standard linear solid the contact tests share, and the closed forms they compare with,
written out here (not through labfric): G(t) = G_inf + G_1 exp(-t/tau) in shear, G'' = G_1 w tau /
(1 + (w tau)^2), tan(delta) peaks at w = sqrt(G_0/G_inf)/tau with tan(delta)_max =
G_1 / (2 sqrt(G_inf G_0)); and the compliance factor of an elastic layer bonded to a rigid back
(Carbone & Mangialardi 2008, J. Mech. Phys. Solids 56:684)."""

from __future__ import annotations

import math

from labfric.models.viscoelastic import PronySeries

G_INF, G_1, TAU = 1.0e6, 9.0e6, 1.0e-2
G_0 = G_INF + G_1
SLS = PronySeries.from_arrays(G_0, [G_1 / G_0], [TAU], G_INF / G_0)


def sls_loss(omega):
    """G''(omega) of the SLS."""
    wt = omega * TAU
    return G_1 * wt / (1.0 + wt * wt)


def sls_complex(omega):
    """G*(omega) = G' + i G'' of the SLS."""
    wt = omega * TAU
    return G_INF + G_1 * wt * wt / (1.0 + wt * wt) + 1j * G_1 * wt / (1.0 + wt * wt)


def layer_S(s, nu):
    """S(s = kH, nu) of a layer bonded at y = H under a frictionless normal load at y = 0: the
    compliance of harmonic k is (1 - nu)/(G k) S."""
    a = 3 - 4 * nu
    return (a * math.sinh(2 * s) - 2 * s) / (a * math.cosh(2 * s) + 2 * s * s + 5 - 12 * nu + 8 * nu * nu)
