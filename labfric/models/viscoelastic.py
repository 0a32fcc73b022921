"""Linear viscoelastic material laws shared by the analyses: Prony series (generalized Maxwell),
WLF and Arrhenius shift factors.

Prony series in the thesis' / ABAQUS convention (physics.md section 1):
    G(t)   = G0 [g_inf + sum_i g_i exp(-t / tau_i)],          sum_i g_i + g_inf = 1
    G'(w)  = G0 [g_inf + sum_i g_i (w tau_i)^2 / (1 + (w tau_i)^2)]
    G''(w) = G0 sum_i g_i (w tau_i) / (1 + (w tau_i)^2)
Evaluation goes through x = ln(w tau) so that tau from 1e-20 to 1e20 s (and the thesis' 2.7e17 s)
neither overflows nor loses the small terms: (wt)^2/(1+(wt)^2) = expit(2x) and
wt/(1+(wt)^2) = 1/(2 cosh x). g_inf is kept explicitly because 1 - sum g_i loses all precision
when g_inf is 1e-9 (thesis Table 18, L-CB40).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def expit(x):
    """The logistic function 1 / (1 + exp(-x)), to full relative precision for any x (exp(-|x|)
    never overflows), without importing scipy.special (0.15 s) when the registry loads this module."""
    x = np.asarray(x, dtype=float)
    e = np.exp(-np.abs(x))
    return np.where(x >= 0.0, 1.0 / (1.0 + e), e / (1.0 + e))


R_GAS = 8.314462618  # J/(mol K)


@dataclass(frozen=True)
class PronySeries:
    """Shear relaxation as a Prony series: ``G0`` in Pa, dimensionless ``g`` and ``g_inf``,
    relaxation times ``tau`` in s."""

    G0: float
    g: tuple[float, ...]
    tau: tuple[float, ...]
    g_inf: float

    @classmethod
    def from_arrays(cls, G0: float, g, tau, g_inf: float | None = None) -> "PronySeries":
        g = tuple(float(v) for v in np.asarray(g, dtype=float).ravel())
        tau = tuple(float(v) for v in np.asarray(tau, dtype=float).ravel())
        if len(g) != len(tau):
            raise ValueError("g and tau must have the same length")
        if g_inf is None:
            g_inf = 1.0 - math.fsum(g)
        return cls(float(G0), g, tau, float(g_inf))

    @classmethod
    def from_table18(cls, compound: str, C10_Pa: float | None = None) -> "PronySeries":
        """The thesis' Table 18 series of ``compound``; G0 = 2 C10 / g_inf with C10 from Table 10
        (the long-term shear modulus of the Yeoh fit is 2 C10), unless ``C10_Pa`` is given."""
        from labfric.data import read_table

        t = read_table("prony_table18.csv")
        rows = t[t["compound"] == compound].sort_values("element")
        if rows.empty:
            raise KeyError(f"no Prony series for {compound!r} in Table 18 "
                           f"(compounds: {', '.join(sorted(t['compound'].unique()))})")
        g = rows["g_i"].to_numpy(float)
        tau = rows["tau_i_s"].to_numpy(float)
        g_inf = 1.0 - math.fsum(g)
        if C10_Pa is None:
            y = read_table("yeoh_table10.csv")
            C10_Pa = float(y.loc[y["compound"] == compound, "C10_MPa"].iloc[0]) * 1e6
        return cls.from_arrays(2.0 * C10_Pa / g_inf, g, tau, g_inf)

    @property
    def G_inf(self) -> float:
        return self.G0 * self.g_inf

    def _x(self, omega):
        omega = np.asarray(omega, dtype=float)
        tau = np.asarray(self.tau, dtype=float)
        with np.errstate(divide="ignore"):
            return np.log(omega)[..., None] + np.log(tau)

    def storage(self, omega):
        """G'(omega) in Pa, omega in rad/s."""
        x = self._x(omega)
        return self.G0 * (self.g_inf + (np.asarray(self.g) * expit(2.0 * x)).sum(axis=-1))

    def loss(self, omega):
        """G''(omega) in Pa, omega in rad/s."""
        x = np.abs(self._x(omega))
        e = np.exp(-x)
        return self.G0 * (np.asarray(self.g) * e / (1.0 + e * e)).sum(axis=-1)

    def complex(self, omega):
        return self.storage(omega) + 1j * self.loss(omega)

    def tan_delta(self, omega):
        return self.loss(omega) / self.storage(omega)

    def relaxation(self, t):
        """G(t) in Pa, t in s."""
        t = np.asarray(t, dtype=float)
        tau = np.asarray(self.tau, dtype=float)
        return self.G0 * (self.g_inf + (np.asarray(self.g) * np.exp(-t[..., None] / tau)).sum(axis=-1))

    def scaled(self, factor: float) -> "PronySeries":
        return PronySeries(self.G0 * factor, self.g, self.tau, self.g_inf)

    def to_dict(self) -> dict:
        return {"G0_Pa": self.G0, "g_inf": self.g_inf,
                "terms": [{"g": g, "tau_s": t} for g, t in zip(self.g, self.tau)]}

    @classmethod
    def from_dict(cls, d: dict) -> "PronySeries":
        """From a ``prony`` result (keys G0_Pa, g_inf, terms[{g, tau_s}])."""
        return cls.from_arrays(d["G0_Pa"], [t["g"] for t in d["terms"]],
                               [t["tau_s"] for t in d["terms"]], d.get("g_inf"))


def wlf_log10_aT(T_C, C1: float, C2: float, Tref_C: float):
    """log10 a_T = -C1 (T - Tref) / (C2 + T - Tref)  (thesis Eq. 16); temperatures in degC."""
    dT = np.asarray(T_C, dtype=float) - Tref_C
    return -C1 * dT / (C2 + dT)


def wlf_rereference(C1: float, C2: float, Tref_C: float, new_Tref_C: float) -> tuple[float, float]:
    """WLF constants for another reference temperature (thesis Eq. 17)."""
    d = new_Tref_C - Tref_C
    return C1 * C2 / (C2 + d), C2 + d


def arrhenius_log10_bT(T_C, Ea_J_mol: float, Tref_C: float):
    """log10 b_T with b_T = exp[(Ea/R)(1/T_ref - 1/T)] (the CLI contract's convention, T in K)."""
    T = np.asarray(T_C, dtype=float) + 273.15
    Tr = Tref_C + 273.15
    return (Ea_J_mol / R_GAS) * (1.0 / Tr - 1.0 / T) / math.log(10.0)


class ShiftedModulus:
    """G*(omega) at another temperature: G'_T(w) = G'_ref(a_T w)/b_T,storage and
    G''_T(w) = G''_ref(a_T w)/b_T,loss (the contract's convention: the isotherm at T moves to the
    reduced frequency a_T f and is multiplied by b_T to land on the master curve)."""

    def __init__(self, base, log10_aT: float, bT_storage: float = 1.0, bT_loss: float = 1.0):
        self.base = base
        self.log10_aT = float(log10_aT)
        self.bT_storage = float(bT_storage)
        self.bT_loss = float(bT_loss)

    def complex(self, omega):
        g = self.base.complex(np.asarray(omega, dtype=float) * 10.0 ** self.log10_aT)
        return g.real / self.bT_storage + 1j * g.imag / self.bT_loss
