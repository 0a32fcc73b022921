"""Steady-state periodic (spectral) solver of viscoelastic hysteresis friction (issue 6, method 1).

Problem
-------
A rubber block (plane strain, linear viscoelastic: a Prony series in shear, bulk elastic) slides
at constant speed ``v`` (m/s) over a rigid periodic substrate z(x) (period L, m) under the nominal
pressure p0 (Pa). The contact is frictionless, so every bit of resistance is viscoelastic loss
(thesis sections 2.9.4, 4.3; physics.md sections 1 and 5). Unknowns: the contact pressure p(x) >= 0
with mean p0 and the approach D; the gap g(x) = D + u(x) - z(x) >= 0 and p g = 0.

Moving-frame convention (this fixes the sign of the friction)
--------------------------------------------------------------
The rubber moves in +x at speed v relative to the substrate; we work in the substrate's frame,
where the steady state is stationary. A rubber material point X sits at x = X + v t, so a surface
harmonic exp(i k x) of the pressure loads it as exp(i k X) exp(i k v t): harmonic k sees the
angular frequency omega = k v (signed). With the e^{+i omega t} convention the complex modulus is
G*(omega) = G'(|omega|) + i sign(omega) G''(|omega|) (G*(-omega) = conj G*(omega), the real-kernel
condition), and the surface compliance of harmonic k is

    u_k = C(k) p_k,   C(k) = (1 - nu) / (G* |k|) * S(|k| h, nu),

u the surface displacement into the rubber (m), h the block height. For a half-space S = 1 and
C = 2 / (E*_ps |k|) with E*_ps = E/(1 - nu^2) = 2 G/(1 - nu) the plane-strain modulus, i.e.
p_k = (E*_ps(omega_k)/2) |k| u_k. The tangential force on the rubber is the pressure on the slopes:
F_x = -int p z' dx (the substrate's normal is (-z', 1)), so the friction coefficient is

    mu = sign(v) <p(x) z'(x)> / p0  (the mean over a period),

positive when the pressure sits on the flanks facing the oncoming rubber (z' > 0 for v > 0), which
is where a delayed (viscoelastic) response puts it. Check (full contact, half-space, z = a cos kx):
u = z - mean, p = p0 + (k a/2)(E*' cos kx - E*'' sin kx), mu = (k a)^2 E*''(k v) / (4 p0) > 0.

Layer bonded to a rigid back (finite ``block_height``)
------------------------------------------------------
The exact plane-strain compliance of an isotropic layer 0 <= y <= h, frictionless normal load at
y = 0, u_x = u_y = 0 at y = h (Carbone & Mangialardi 2008, J. Mech. Phys. Solids 56:684, the
form used here): with s = |k| h,

    S(s, nu) = [(3 - 4 nu) sinh 2s - 2 s] / [(3 - 4 nu) cosh 2s + 2 s^2 + 5 - 12 nu + 8 nu^2].

Derivation (kept short): u_x, u_y ~ exp(i k x) turn Navier's equations into the first-order
system d/dy [U, V, sxy, syy] = M [U, V, sxy, syy] with constant M (sxy = mu (U' + i k V),
syy = (lambda + 2 mu) V' + i k lambda U, i k sxx + sxy' = 0, i k sxy + syy' = 0); its general
solution is (A + B y) e^{-ky} + (C + D y) e^{ky}; the four conditions sxy(0) = 0, syy(0) = -p,
U(h) = V(h) = 0 give V(0)/p = the expression above. Limits: S -> 1 for s -> inf (half-space);
for s -> 0, C -> h (1 + nu)(1 - 2 nu)/(E (1 - nu)) (constrained compression) and, incompressible,
C -> k^2 h^3/(3 G) (squeeze flow). tests/contact/test_contact_spectral.py checks the closed form against
the numerical transfer matrix expm(M h). By the correspondence principle the same formula holds
with complex G*(omega) and the complex nu(omega) = (3K - 2G*)/(2(3K + G*)) of a material whose
bulk modulus K is elastic (the ABAQUS-style shear-only Prony series; K from ``poisson`` at the
relaxed modulus, K = inf for nu = 0.5). ``bulk="constant_poisson"`` keeps nu fixed instead.

Solving the unilateral contact: storage-compliance splitting (provably convergent)
----------------------------------------------------------------------------------
C is a circulant, real, non-symmetric operator (its symbol C_n is complex); its symmetric part has
the positive symbol Re C_n, so the contact problem is a strongly monotone variational inequality:
find p in K = {p >= 0, mean p = p0} with <C p - z, q - p> >= 0 for all q in K. Let W be the
symmetric circulant with symbol w_n = 1/Re(1/C_n), the compliance of an *elastic* block with the
storage stiffness at each harmonic's own frequency. The iteration

    p_{j+1} = argmin_{q in K} 1/2 q.W q - q.(z + (W - C) p_j)

is the W-metric projection step p_{j+1} = P_K^W(p_j - W^{-1}(C p_j - z)); each step is an elastic
contact problem on the modified profile z + (W - C) p_j, solved by the Polonsky-Keer constrained
conjugate gradient (Wear 231 (1999) 206). Its fixed points are exactly the solutions, and it is a
contraction in the W-norm: per harmonic the error is multiplied by |1 - C_n/w_n| = sin(delta_n),
delta_n the loss angle of harmonic n (= atan tan_delta(omega_n) for constant nu), because the
projection is non-expansive in that norm. Hence q = max_n sin(delta_n) < 1 (q = 0 elastic: one
step) and ||p_j - p*||_W <= q/(1 - q) ||p_j - p_{j-1}||_W, the stopping test used. The
real metric with symbol |C_n|/cos(delta_n) is the best one possible for such a step. The
elastic sub-problems are solved inexactly, to a tenth of the last outer change, and the last one
tightly (the bound assumes exact sub-problems; the result reports the complementarity residual,
max |gap| on the contact and the largest penetration, as an independent check). Cost per inner
iteration: four real FFTs of N points (N log N; the operator and the preconditioner, see
``PRECONDITIONER_EXPONENT``; the preconditioner's in single precision, ``_apply_single``), and
A x carried from step to step (``labfric.contact.cg``); about 5-30 inner iterations per outer
one, a loose sub-problem at most ``INNER_ITERATION_CAP``, starting along a direction conjugate to
the one the sub-problem before ended on (``RECYCLE_OUTER_LIMIT``).

Cost on the demo's granite (issue 21; 4 speeds, 65536 points at the top rung): serial CPU of the
curve 17.9 -> 9.0 s measured side by side on the same loaded machine, estimate 0.007249 ->
0.007241 (warm preconditioner, the cap, per-speed stop, sparse carry, single-precision
preconditioner); then FFT work 7.44 -> 6.59 G (n log2 n summed; ``elastic_operator`` made once
per solve, rfft(p) carried between outer iterations, ``INNER_ITERATION_MIN``), estimate
0.007241 -> 0.006279 (0.1 m/s now estimated by ``richardson_estimate``: 0.0072 -> 0.0017);
then each speed climbs its ladder without waiting for the others' rungs (``_run_ladders``): on 2
workers the rungs' makespans summed 3.46 s of the serial per-job CPU (6.29 s), pipelined 3.15 s,
the same states; and the loose sub-problems start along a direction conjugate to the last one's
(``RECYCLE_OUTER_LIMIT``): CG iterations of the curve 3071 -> 2253, serial CPU about 6 -> 3.6 s,
estimate 0.006279 -> 0.006245. ``labfric bench fe`` has the step through the runner, alone and
in the demo's steps.

Outputs per speed: mu (pressure on the slopes) and, as a cross-check, mu from the dissipated
power, D_diss / (p0 v) = sum_n 2 k_n (-Im C_n) |p_n|^2 / p0 (the loss of each harmonic; equal to
the first only if the gap is closed wherever p > 0), the contact-area fraction, the mean depth of
the rubber below the asperity-tip plane over the cycle of a material point, its cycle amplitude,
and the pressure profile. ``dissipation_profile`` gives the x-mean dissipation density against
depth from the harmonic field of each surface harmonic (derivation in its docstring). Speed 0 is
the static elastic contact with the relaxed modulus G*(0) = G_inf (one elastic step, q = 0).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from scipy import fft as _fft

from labfric.contact.cg import constrained_cg
# the dissipation density against depth lives in its own module; its names are this one's too
from labfric.contact.spectral_dissipation import default_depths, dissipation_profile, exponential_fit  # noqa: F401
from labfric.models.viscoelastic import ShiftedModulus  # noqa: F401  (the series at another temperature)

__all__ = ["ViscoelasticBlock", "ShiftedModulus", "SteadyContact", "HysteresisCurve",
           "solve_steady_contact", "solve_curve", "mu_from_energy", "layer_factor",
           "polonsky_keer", "contact_fraction", "contact_runs", "error_estimates", "richardson_estimate",
           "dissipation_profile", "exponential_fit", "default_depths", "on_grid"]


# ---------------------------------------------------------------------------------------------
# material and block
# ---------------------------------------------------------------------------------------------

def _signed_modulus(material, omega) -> np.ndarray:
    """G*(omega) for signed omega (rad/s): conj for omega < 0 (real kernel in time)."""
    omega = np.asarray(omega, dtype=float)
    g = np.asarray(material.complex(np.abs(omega)), dtype=complex)
    return np.where(omega < 0.0, np.conj(g), g)


def layer_factor(s, nu) -> np.ndarray:
    """S(s, nu) of a layer bonded to a rigid back, s = |k| h (see the module docstring); nu may be
    complex. Written with exp(-2s) so that thick layers neither overflow nor lose digits."""
    s = np.asarray(s, dtype=float)
    nu = np.asarray(nu)
    e = np.exp(-2.0 * s)
    sech = 2.0 * e / (1.0 + e * e)
    tanh = (1.0 - e * e) / (1.0 + e * e)
    a = 3.0 - 4.0 * nu
    numerator = a * tanh - 2.0 * s * sech
    # For thin layers the numerator cancels to O(s^3); use its Taylor series there.
    small = s < 1e-3
    if np.any(small):
        series = 4.0 * s * (1.0 - 2.0 * nu) + s ** 3 * (-4.0 + 32.0 * nu / 3.0)
        numerator = np.where(small, series, numerator)
    denominator = a + (2.0 * s * s + 5.0 - 12.0 * nu + 8.0 * nu * nu) * sech
    return numerator / denominator


@dataclass(frozen=True)
class ViscoelasticBlock:
    """The rubber block: ``material`` has ``complex(omega) -> G*`` in Pa (omega in rad/s >= 0;
    a ``labfric.models.viscoelastic.PronySeries`` or ``ShiftedModulus``), ``poisson`` (0.5 = incompressible),
    ``height_m`` (None = half-space), ``bulk``: 'elastic' (K fixed from ``poisson`` at the relaxed
    modulus, the default) or 'constant_poisson' (nu the same at every frequency)."""

    material: Any
    poisson: float = 0.5
    height_m: float | None = None
    bulk: str = "elastic"

    def __post_init__(self):
        if not (-1.0 < self.poisson <= 0.5):
            raise ValueError(f"poisson must be in (-1, 0.5], got {self.poisson}")
        if self.height_m is not None and not self.height_m > 0.0:
            raise ValueError(f"block height must be > 0 m, got {self.height_m}")
        if self.height_m is not None and math.isinf(self.height_m):
            object.__setattr__(self, "height_m", None)  # infinitely high: a half-space
        if self.bulk not in ("elastic", "constant_poisson"):
            raise ValueError("bulk must be 'elastic' or 'constant_poisson'")

    @property
    def relaxed_shear_modulus(self) -> float:
        return float(np.real(np.asarray(self.material.complex(np.array([0.0])))[0]))

    @property
    def bulk_modulus(self) -> float:
        nu = self.poisson
        if nu >= 0.5:
            return math.inf
        return 2.0 * self.relaxed_shear_modulus * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu))

    def shear_modulus(self, omega) -> np.ndarray:
        return _signed_modulus(self.material, omega)

    def poisson_at(self, G) -> np.ndarray:
        G = np.asarray(G, dtype=complex)
        if self.bulk == "constant_poisson" or self.poisson >= 0.5:
            return np.full(G.shape, complex(self.poisson))
        K = self.bulk_modulus
        return (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G))

    def plane_strain_modulus(self, omega) -> np.ndarray:
        """E*_ps(omega) = 2 G*/(1 - nu) in Pa (signed omega)."""
        G = self.shear_modulus(omega)
        return 2.0 * G / (1.0 - self.poisson_at(G))

    def compliance(self, k, speed: float) -> np.ndarray:
        """C(k) in m/Pa per unit pressure amplitude, for wavenumbers k != 0 (rad/m), at the
        harmonic frequencies omega = k v."""
        k = np.asarray(k, dtype=float)
        G = self.shear_modulus(k * speed)
        nu = self.poisson_at(G)
        C = (1.0 - nu) / (G * np.abs(k))
        if self.height_m is not None:
            C = C * layer_factor(np.abs(k) * self.height_m, nu)
        return C


# ---------------------------------------------------------------------------------------------
# the elastic inner problem: Polonsky-Keer constrained conjugate gradient
# ---------------------------------------------------------------------------------------------

def _apply(symbol: np.ndarray, f: np.ndarray, n: int) -> np.ndarray:
    f_hat = _fft.rfft(f)
    f_hat *= symbol
    return _fft.irfft(f_hat, n=n, overwrite_x=True)


def _apply_single(symbol32: np.ndarray, f: np.ndarray, n: int) -> np.ndarray:
    """``_apply`` in single precision (``symbol32`` float32), returned in double: for the preconditioner only. A preconditioner changes the CG's path, not its
    answer (the gradient, the steps and A x stay double), and 7 digits are far more than it needs;
    single-precision FFTs of 65536 points took 0.86 ms a pair against 3.3 ms in double (they fit
    the cache)."""
    f_hat = _fft.rfft(f.astype(np.float32))
    f_hat *= symbol32
    return _fft.irfft(f_hat, n=n, overwrite_x=True).astype(np.float64)


#: The search directions are preconditioned by the circulant with symbol w^-e, a fractional power
#: of the stiffness (e = 1 would invert the compliance exactly in full contact). The compliance of
#: the contact spots is ill-conditioned at fine scales (symbol ~ 1/|k|), which CG resolves slowly;
#: on partial contact the exact inverse over-corrects. Measured on the sample granite (one elastic
#: sub-problem from a uniform start, tol 1e-8): 503 / 1101 / 1446 iterations unpreconditioned at
#: 8192 / 16384 / 32768 points, 153 / 260 / 408 with e = 1; e = 0.35 / 0.5 / 0.65 / 0.8 take
#: 295 / 221 / 199 / 180 at 16384 and 688 / 489 / 377 / 363 at 65536, the time is least at
#: e = 0.65. The whole viscoelastic solve (0.1 m/s, 65536 points) went from 36 s to 3.3 s.
PRECONDITIONER_EXPONENT = 0.65

#: The exponent for a warm start (the previous outer iteration's pressure, or the coarser rung's):
#: the contact set is then nearly right and the fuller inverse pays. Measured on the demo's
#: granite sub-problems (issue 21; the whole viscoelastic solve from the 32768-point rung's
#: pressure, tol 1e-5): inner iterations at 65536 points with e = 0.65 / 0.9 / 1.0 / 1.2:
#: 878 / 524 / 550 / - at 0.1 m/s, 429 / 274 / 221 / 252 at 0.01 m/s, 308 / 164 / 162 / 164 at
#: 1 mm/s; at 32768 points (0.1 m/s) 690 / 474 / 412 / 388 (1.1). mu the same to 1e-6.
WARM_PRECONDITIONER_EXPONENT = 1.0

#: CG iterations allowed to a loose (not the last) elastic sub-problem of the viscoelastic
#: iteration: a sub-problem is only a step of the outer fixed point, and the CG's later
#: iterations there polish a right-hand side the next step changes. The last sub-problem, on
#: which the stopping bound rests, is solved to its tolerance without a cap.
INNER_ITERATION_CAP = 20

#: ... and at least this many: the CG stops when an iteration changes p by less than the loose
#: tolerance, which its first step from a warm start often does while the sub-problem is far from
#: solved (on the demo's granite every other outer iteration was such a one-step solve, its bound
#: not the fixed point's, the next one moving p ten times as much). FFT work (n log2 n summed)
#: with at least 1 / 5 iterations: the demo granite curve 7.39 / 6.59 G, the same granite at 0.3,
#: 3, 30, 300 mm/s 9.24 / 8.70 G, the multi-indenter's 13 speeds 0.024 / 0.037 G (a few
#: milliseconds); 3 and 8 iterations measured no better (on the curve before the resolution
#: test of the Richardson stop: 1 / 3 / 5 / 8 took 4.72 / 4.52 / 4.25 / 4.26 G).
INNER_ITERATION_MIN = 5


#: A loose sub-problem's CG starts along its preconditioned gradient made A-conjugate to the
#: last search direction of the sub-problem before (``constrained_cg``'s ``memory``): the
#: sub-problems of the viscoelastic iteration share their operator W and differ only in the
#: right-hand side z + (W - C) p, so that direction is the one the iteration was converging
#: along, and a plain restart threw it away at every outer iteration. The last (tight)
#: sub-problem, on which the stopping bound rests, starts plainly. Measured on the demo's granite
#: (issue 21, serial, the whole ladder): CG iterations 3071 -> 2253, at 65536 points 446 / 187 /
#: 134 -> 330 / 116 / 62 (0.1 m/s, 10 mm/s, 0.1 mm/s), the same rungs and estimate kinds, mu
#: within 5e-5, estimate 0.006279 -> 0.006245. Beyond this many outer iterations a solve goes on
#: with plain restarts (a safeguard; no solve of the demo took more than 37).
RECYCLE_OUTER_LIMIT = 100


def elastic_operator(w_hat: np.ndarray, n: int, exponent: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """What ``polonsky_keer`` needs of the compliance symbol ``w_hat`` beside itself: the
    preconditioner's symbol w^-e in single precision and the circulant's first column (its other
    columns are shifts of it). The viscoelastic iteration solves one sub-problem per outer
    iteration with the same symbol, so it makes these once (``prepared``)."""
    e = PRECONDITIONER_EXPONENT if exponent is None else float(exponent)
    positive = w_hat > 0.0
    symbol = np.where(positive, np.where(positive, w_hat, 1.0) ** -e, 0.0)
    # not rescaled: the CG's overlap push (step * gap) depends on the preconditioner's scale
    return symbol.astype(np.float32), _fft.irfft(w_hat, n=n)


def polonsky_keer(w_hat: np.ndarray, z: np.ndarray, mean_pressure: float,
                  p_start: np.ndarray | None = None, tol: float = 1e-10,
                  max_iter: int | None = None,
                  exponent: float | None = None,
                  prepared: tuple[np.ndarray, np.ndarray] | None = None,
                  min_iter: int = 1, memory: dict | None = None) -> tuple[np.ndarray, int, float]:
    """Minimise 1/2 p.W p - p.z over p >= 0 with mean(p) = mean_pressure (the elastic frictionless
    contact with compliance symbol ``w_hat`` (real, >= 0, rfft layout, w_hat[0] = 0) against the
    profile ``z``); Polonsky & Keer (1999), load-controlled form. Returns (p, iterations, last
    relative change sum|p - p_old| / sum p). ``exponent``: of the preconditioner w^-e
    (default ``PRECONDITIONER_EXPONENT``; ``WARM_PRECONDITIONER_EXPONENT`` from a near solution);
    ``prepared``: ``elastic_operator(w_hat, n, exponent)`` when the caller has it already;
    ``min_iter``: CG iterations before the change may stop it; ``memory``: a dict carried from one
    call to the next on the same ``w_hat`` (``labfric.contact.cg``)."""
    n = z.size
    symbol32, kernel = elastic_operator(w_hat, n, exponent) if prepared is None else prepared

    def columns(at: np.ndarray, values: np.ndarray) -> np.ndarray:
        out = np.zeros(n)
        for j, v in zip(at.tolist(), values.tolist()):
            out[j:] += v * kernel[:n - j]
            if j:
                out[:j] += v * kernel[n - j:]
        return out

    return constrained_cg(lambda f: _apply(w_hat, f, n), z, float(mean_pressure) * n, start=p_start,
                          tol=tol, max_iter=max_iter or max(200, 40 * math.isqrt(n)),
                          precondition=lambda f: _apply_single(symbol32, f, n), apply_columns=columns,
                          sparse_points=2 * max(1, n.bit_length() - 1), min_iter=min_iter, memory=memory)


# ---------------------------------------------------------------------------------------------
# one speed
# ---------------------------------------------------------------------------------------------

@dataclass
class SteadyContact:
    """The steady sliding state at one speed on a grid of ``n`` points over one period."""

    speed_m_s: float
    x_m: np.ndarray
    z_m: np.ndarray            # substrate heights
    pressure_Pa: np.ndarray
    surface_m: np.ndarray      # rubber surface height D + u(x)
    approach_m: float          # D
    mu: float                  # from the pressure on the slopes
    mu_energy: float           # from the dissipated power
    contact_fraction: float
    indentation_mean_m: float  # mean depth below the tip plane over a material point's cycle
    indentation_amplitude_m: float  # half the peak-to-peak swing of that depth
    indentation_max_m: float   # the deepest point of the rubber surface below the tip plane
    indentation_cavity_m: float  # depth at the cavity centre (lowest substrate point)
    full_contact: bool
    outer_iterations: int
    inner_iterations: int
    contraction: float         # q = max sin(delta_n)
    error_bound: float         # W-norm bound on the remaining iteration error (relative)
    complementarity: float     # max |gap| in contact and max penetration, relative to the profile height
    iteration_converged: bool = True
    narrowest_contact_nodes: int = 0  # grid nodes in the narrowest contact patch
    # share of the load on patches narrower than UNRESOLVED_PATCH_NODES grid points: on a rough
    # profile there are always spots just touching; what matters is the load they carry
    unresolved_load_fraction: float = 0.0
    wall_time_s: float = 0.0


#: a contact patch narrower than this many grid points is not resolved
UNRESOLVED_PATCH_NODES = 5
#: ... and a state with more than this share of its load on such patches is not resolved (the
#: result warns; the ladder's Richardson stop is not taken on it)
UNRESOLVED_LOAD_LIMIT = 0.02


def _rfft_weights(n: int) -> np.ndarray:
    w = np.full(n // 2 + 1, 2.0)
    w[0] = 1.0
    if n % 2 == 0:
        w[-1] = 1.0
    return w


def _operators(block: ViscoelasticBlock, period: float, n: int, speed: float):
    """(k_n, C_n, w_n, contraction q) in rfft layout; C_0 = w_0 = 0 (the mean displacement
    belongs to the approach D). The Nyquist harmonic (n even) is made real (its sign of k is
    ambiguous on the grid): C = w = Re C there."""
    k = 2.0 * math.pi * np.arange(n // 2 + 1) / period
    C = np.zeros(k.size, dtype=complex)
    C[1:] = block.compliance(k[1:], speed)
    if n % 2 == 0:
        C[-1] = C[-1].real
    stiffness_real = np.zeros(k.size)
    stiffness_real[1:] = (1.0 / C[1:]).real
    w = np.zeros(k.size)
    w[1:] = 1.0 / stiffness_real[1:]
    if n % 2 == 0:
        w[-1] = C[-1].real
    if np.any(w[1:] <= 0.0) or not np.all(np.isfinite(w[1:])):
        raise ValueError("the block's storage compliance is not positive at every harmonic")
    sin_delta = np.abs(C[1:].imag) / np.abs(C[1:])
    return k, C, w, float(sin_delta.max(initial=0.0))


def solve_steady_contact(profile, block: ViscoelasticBlock, pressure_Pa: float, speed_m_s: float,
                         n: int, tol: float = 1e-6, max_outer: int = 500,
                         p_start: np.ndarray | None = None) -> SteadyContact:
    """The steady periodic sliding contact at one speed on ``n`` grid points (see the module
    docstring). ``profile`` is a ``labfric.contact.substrates.Profile``; ``tol`` bounds the remaining
    iteration error of the pressure in the W-norm, relative to its fluctuation."""
    t0 = time.perf_counter()
    if not pressure_Pa > 0.0:
        raise ValueError(f"nominal pressure must be > 0 Pa, got {pressure_Pa}")
    period = float(profile.period_m)
    x, z, slope = profile.sample(int(n))
    n = x.size
    k, C, w, q = _operators(block, period, n, speed_m_s)
    weights = _rfft_weights(n)
    p0 = float(pressure_Pa)
    z_hat = _fft.rfft(z)

    def w_norm(f_hat):
        return math.sqrt(float((weights[1:] * w[1:] * np.abs(f_hat[1:]) ** 2).sum()))

    # Full contact: the linear problem C p = z - D has the explicit solution; it is the answer
    # whenever it is non-negative everywhere.
    p_hat = np.zeros_like(z_hat)
    p_hat[1:] = z_hat[1:] / C[1:]
    p_hat[0] = p0 * n
    p_full = _fft.irfft(p_hat, n=n)
    outer = inner = 0
    bound = 0.0
    if p_full.min() >= 0.0:
        p = p_full
        full = True
    else:
        full = False
        p = np.full(n, p0) if p_start is None else np.array(p_start, dtype=float)
        # Inexact inner solves: each elastic sub-problem is solved only to a tenth of the last
        # outer change (never looser than needed at the end), which keeps the iteration a
        # convergent inexact fixed-point scheme at a tenth of the cost of exact solves.
        final_inner_tol = max(1e-13, 0.05 * tol * (1.0 - q))
        last_change = 1.0 if q > 0.0 else 0.0  # elastic: a single, tight step is exact
        correction = w - C  # zero for the mean and for an elastic harmonic
        operators = {}          # per preconditioner exponent: elastic_operator, made once
        p_hat = _fft.rfft(p)    # carried: the next z_eff and the bound's norms reuse each rfft
        memory: dict = {}       # a loose sub-problem's last search direction, for the next one
        for outer in range(1, max_outer + 1):
            z_eff = z + _fft.irfft(correction * p_hat, n=n)
            inner_tol = max(final_inner_tol, 0.1 * last_change)
            exponent = WARM_PRECONDITIONER_EXPONENT if (p_start is not None or outer > 1) else PRECONDITIONER_EXPONENT
            if exponent not in operators:
                operators[exponent] = elastic_operator(w, n, exponent)
            loose = inner_tol > final_inner_tol
            p_new, its, _ = polonsky_keer(w, z_eff, p0, p_start=p, tol=inner_tol,
                                          max_iter=INNER_ITERATION_CAP if loose else None,
                                          exponent=exponent, prepared=operators[exponent],
                                          min_iter=INNER_ITERATION_MIN if loose else 1,
                                          memory=memory if loose and outer <= RECYCLE_OUTER_LIMIT else None)
            inner += its
            last_change = float(np.abs(p_new - p).sum() / (n * p0))
            p_new_hat = _fft.rfft(p_new)
            size = w_norm(p_new_hat) or 1.0
            bound = (q / (1.0 - q)) * w_norm(p_new_hat - p_hat) / size if q > 0.0 else 0.0
            p, p_hat = p_new, p_new_hat
            if bound < tol:
                if inner_tol <= final_inner_tol:
                    break
                last_change = 0.0  # converged with loose sub-problems: finish with a tight one
    if full:
        p_hat = _fft.rfft(p)
    u = _fft.irfft(C * p_hat, n=n)
    contact = p > 0.0
    runs = contact_runs(p)
    D = float(np.mean((z - u)[contact]))
    surface = D + u
    gap = surface - z
    height_scale = float(z.max() - z.min()) or 1.0
    complementarity = float(max(np.abs(gap[contact]).max(initial=0.0),
                                max(0.0, -gap[~contact].min(initial=0.0)))) / height_scale
    direction = 1.0 if speed_m_s >= 0.0 else -1.0
    mu = direction * float(np.mean(p * slope)) / p0
    P = p_hat / n
    dissipation = float((weights[1:] * (-C[1:].imag) * k[1:] * np.abs(P[1:]) ** 2).sum())
    mu_energy = direction * dissipation / p0
    top = float(profile.top_m)
    depth = top - surface
    cavity = int(np.argmin(z))
    return SteadyContact(
        speed_m_s=float(speed_m_s), x_m=x, z_m=z, pressure_Pa=p, surface_m=surface, approach_m=D,
        mu=mu, mu_energy=mu_energy, contact_fraction=contact_fraction(p, period),
        indentation_mean_m=top - D, indentation_amplitude_m=0.5 * float(depth.max() - depth.min()),
        indentation_max_m=float(depth.max()), indentation_cavity_m=float(depth[cavity]),
        full_contact=full, outer_iterations=outer, inner_iterations=inner, contraction=q,
        error_bound=bound, complementarity=complementarity,
        iteration_converged=bool(full or bound < tol),
        narrowest_contact_nodes=min((b - a + 1 for a, b in runs), default=n),
        unresolved_load_fraction=unresolved_load_fraction(p, runs),
        wall_time_s=time.perf_counter() - t0)


def contact_fraction(p: np.ndarray, period: float) -> float:
    """Contact length / period from nodal pressures. Each contact run's ends are placed between
    the last loaded node and the first free one by the square-root edge law p ~ sqrt(s) of a
    smooth contact edge (p^2 linear in the distance s): a sub-cell estimate; a node that is alone
    counts one cell."""
    n = p.size
    count = int((p > 0.0).sum())
    if count == n:
        return 1.0
    if count == 0:
        return 0.0
    start = int(np.argmin(p > 0.0))
    q = np.roll(p, -start)
    length = 0.0
    for a, b in contact_runs(q):
        run = b - a + 1
        if run < 2:
            length += 1.0
            continue
        length += (run - 1) + edge_offset(q[a], q[a + 1]) + edge_offset(q[b], q[b - 1])
    return float(length / n)


def unresolved_load_fraction(p: np.ndarray, runs: list[tuple[int, int]] | None = None) -> float:
    """Share of the load sum(p) carried by contact patches narrower than UNRESOLVED_PATCH_NODES
    (``runs``: ``contact_runs(p)`` when the caller has it already)."""
    on = p > 0.0
    if on.all() or not on.any():
        return 0.0
    rolled = np.roll(p, -int(np.argmin(on)))  # the frame of contact_runs
    runs = contact_runs(p) if runs is None else runs
    small = sum(float(rolled[a:b + 1].sum()) for a, b in runs if b - a + 1 < UNRESOLVED_PATCH_NODES)
    return small / float(p.sum())


def contact_runs(p: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) node of each contact patch (p > 0) of a periodic array, in the array rotated
    so that it starts at a free node (a patch across the period's end is one patch); empty when
    every node is loaded."""
    on = p > 0.0
    if on.all() or not on.any():
        return []
    start = int(np.argmin(on))
    on = np.roll(on, -start)
    edges = np.diff(on.astype(np.int8))
    first = np.nonzero(edges == 1)[0] + 1
    last = np.nonzero(edges == -1)[0]
    if on[-1]:
        last = np.append(last, on.size - 1)
    return list(zip(first.tolist(), last.tolist()))


def edge_offset(p_edge: float, p_inner: float) -> float:
    """Distance (in cells) from the outermost loaded node to the edge, from p^2 linear in s (the
    square-root pressure of a contact edge); the finite-strain FE's contact fraction uses it too."""
    drop = p_inner * p_inner - p_edge * p_edge
    if drop <= 0.0:
        return 0.5
    return float(min(1.0, p_edge * p_edge / drop))


# ---------------------------------------------------------------------------------------------
# a curve over speeds, with a resolution ladder and a Richardson-type error estimate
# ---------------------------------------------------------------------------------------------

@dataclass
class HysteresisCurve:
    speeds_m_s: list[float]
    states: list[SteadyContact]            # at the final resolution
    resolution: int
    error_estimate: list[float]            # relative error estimate of mu per speed (error_estimates)
    area_error_estimate: list[float]       # the same for the contact-area fraction
    ladder: list[dict]                     # resolution, time, max error estimate per rung
    tolerance: float
    converged: bool
    wall_time_s: float
    coarse: list[list[SteadyContact]] = field(default_factory=list)  # each speed's N/2 and N/4 rungs
    # per speed, what its error_estimate is: "rungs" (error_estimates) or "richardson" (richardson_estimate)
    estimate_kind: list[str] = field(default_factory=list)

    @property
    def mu(self) -> list[float]:
        return [s.mu for s in self.states]

    @property
    def resolutions(self) -> list[int]:
        """Each speed's final resolution (a speed stops at the rung where its estimate is met)."""
        return [int(s.x_m.size) for s in self.states]


def _solve_one(args) -> SteadyContact:
    profile, block, pressure, speed, n, tol, p_start = args
    return solve_steady_contact(profile, block, pressure, speed, n, tol=tol, p_start=p_start)


def _periodic_linear(values: np.ndarray, n: int) -> np.ndarray:
    """Periodic samples ``values`` (m points from x = 0) linearly interpolated to n points."""
    m = values.size
    t = np.arange(n) * (m / n)
    i = np.floor(t).astype(int)
    w = t - i
    return (1.0 - w) * values[i % m] + w * values[(i + 1) % m]


def _refined(state: SteadyContact | None, n: int) -> np.ndarray | None:
    """A rung's pressure on the next rung's grid of ``n`` points (periodic linear interpolation),
    the warm start of its iteration; None when there is no coarser state or the grids differ by
    other than a factor."""
    if state is None or state.full_contact:
        return None
    if n % state.x_m.size:
        return None
    return np.maximum(_periodic_linear(np.asarray(state.pressure_Pa), n), 0.0)


def on_grid(state: SteadyContact, profile, n: int) -> SteadyContact:
    """``state`` shown on a finer grid of ``n`` points (a multiple of its own): the profile sampled
    there, pressure and rubber surface linearly interpolated; its numbers (mu, area, ...) are its
    own. For tables and figures that put the speeds side by side when the ladder stopped some of
    them earlier than others; nothing is solved."""
    if state.x_m.size == n:
        return state
    from dataclasses import replace

    x, z, _ = profile.sample(int(n))
    return replace(state, x_m=x, z_m=z,
                   pressure_Pa=np.maximum(_periodic_linear(np.asarray(state.pressure_Pa), n), 0.0),
                   surface_m=_periodic_linear(np.asarray(state.surface_m), n))


def _run_ladders(first: list, solve_next, pool, workers: int = 1, progress_rung=None) -> None:
    """Every speed up its own ladder, each rung of a speed as soon as its rung before is done (no
    rung waits for the other speeds': on the demo's granite the last rung of 0.1 m/s took 1.6 s
    while the other worker finished the three other speeds in 1.4 s and then waited, at every rung).
    ``first``: one job per speed (args of ``_solve_one``); ``solve_next(i, state)`` records speed
    i's state and returns its next job or None. With a ``pool`` at most ``workers`` jobs are in
    flight: the coarser rungs first (a speed's chain is known only as it climbs: the heaviest
    speed's first rung must not wait behind another's later ones), among the jobs of one rung the
    heaviest first, by the inner iterations times the points of the speed's rung before (the work
    of a rung follows the one before: on the demo's granite 0.1 m/s, whose loss angle is largest,
    takes as much as the three other speeds together), the slowest speeds first at the first rung
    (their contacts are the widest). Without a pool the jobs run here, one after the other, in the
    same order."""
    import heapq

    from concurrent.futures import FIRST_COMPLETED, wait

    queue = [(job[4], abs(job[3]), i, job) for i, job in enumerate(first)]  # (points, weight, speed, job)
    heapq.heapify(queue)
    flying: dict = {}  # future -> speed
    while queue or flying:
        if pool is None:
            _, _, i, job = heapq.heappop(queue)
            if progress_rung is not None:
                progress_rung(job[4])
            finished = [(i, _solve_one(job))]
        else:
            while queue and len(flying) < workers:
                _, _, i, job = heapq.heappop(queue)
                if progress_rung is not None:
                    progress_rung(job[4])
                flying[pool.submit(_solve_one, job)] = i
            done, _ = wait(list(flying), return_when=FIRST_COMPLETED)
            finished = [(flying.pop(f), f.result()) for f in done]
        for i, state in finished:
            job = solve_next(i, state)
            if job is not None:
                heapq.heappush(queue, (job[4], -float(state.inner_iterations) * state.x_m.size, i, job))


def default_start_resolution(profile) -> int:
    """First rung of the ladder (the result comes from the third, 4x finer): the smallest power of
    two with >= 128 points per period and >= 16 per finest wavelength of an analytic profile; for
    a measured profile a quarter of its number of samples (the third rung then holds them all)."""
    samples = getattr(profile, "n_points", None)
    if samples:
        n = max(128.0, 0.25 * float(samples))
    else:
        n = max(128.0, 16.0 * profile.period_m / profile.smallest_wavelength_m)
    return 1 << int(math.ceil(math.log2(n) - 1e-9))


def error_estimates(fine: list[SteadyContact], middle: list[SteadyContact],
                    coarse: list[SteadyContact], quantity: str = "mu") -> list[float]:
    """max(|mu_N - mu_N/2|, |mu_N/2 - mu_N/4|) / |mu_N| per speed. The discretisation error of mu
    falls roughly like N^-2 but not monotonically (the contact edges move across grid cells), so
    the last difference alone can be small by chance; the larger of the last two bounded the true
    error in 167 of 170 cases of a sweep (4 profiles, 2 pressures, 5 speeds, N = 512..8192) and
    was short by at most a factor 1.4 in the other three."""
    out = []
    for f, m, c in zip(fine, middle, coarse):
        if quantity == "mu" and f.speed_m_s == 0.0:
            # static (elastic) contact: mu is exactly 0 (no loss); what is left is iteration noise
            out.append(0.0)
            continue
        a, b, d = (getattr(s, quantity) for s in (f, m, c))
        estimate = max(abs(a - b), abs(b - d)) / max(abs(a), 1e-300)
        if quantity == "contact_fraction" and f.speed_m_s == 0.0 and 0.0 < a < 1.0:
            # the area counts grid points: a contact a few points wide can read the same on all
            # three rungs (1, 2, 4 points) and look converged; it is known to one point at best
            estimate = max(estimate, 1.0 / (a * f.x_m.size))
        out.append(estimate)
    return out


#: the ratios of consecutive rung differences ``richardson_estimate`` trusts: at least 2 (first
#: order under halving) and at most 2^4; the two measured ratios within this factor of each other
RICHARDSON_RATIOS = (2.0, 16.0)
RICHARDSON_RATIO_AGREEMENT = 1.5


def richardson_estimate(mus: Sequence[float], mu_energy: float, floor: float = 0.0) -> float | None:
    """The relative error of the last of four rungs' ``mus`` (each with twice the points of the
    one before) from the remaining geometric tail, or None where the rungs are not in the
    asymptotic range. With the differences d1, d2, d3 of the four values of one sign and their
    ratios r1 = d1/d2, r2 = d2/d3 both in ``RICHARDSON_RATIOS`` and within
    ``RICHARDSON_RATIO_AGREEMENT`` of each other, the error of the last value is the tail
    |d3| / (r - 1) of a geometric sequence (Richardson's extrapolation with the measured order
    log2 r), taken with the slower ratio r = min(r1, r2); the estimate is the larger of that tail
    and the gap to mu from the dissipated power (``mu_energy``, the independent way to mu on the
    same rung, as in ``fe_curve.steady_estimate``), and never below ``floor`` (``solve_curve``:
    a tenth of the tolerance). The floor is there because at that level the rungs' differences
    are no longer the discretisation's alone: the iteration error (at the ladder's solver_tol of
    1e-5, mu moved by 2.2e-4 relative against a 1e-9 solve) and a contact edge jumping a cell on
    a later rung (a 1025-sample crop of the sample granite at 0.1 mm/s: ratios 11.4 and 9.5 up to
    8192 points, tail 5e-5, then 16384 points moved mu by 7e-4).

    Why: ``error_estimates`` takes the larger of the last two differences because the edges of
    the contact jump from cell to cell, which is right on a ragged sequence but, on a sequence that
    has settled into its order, is the error times r - 1 and more (the demo's granite at 0.1 m/s:
    differences 4.2e-3, 8.2e-4, 1.1e-4 at 16384, 32768, 65536 points, ratios 5.1 and 7.2: tail
    0.03 %, gap 0.17 %, estimate 0.17 % against the rungs' 0.72 %; a 131072-point solve moves mu
    by 0.06 % (its ratio falls to 1.7) and its mu from the dissipation meets mu from the slopes
    there: the gap is what bounds it. The ragged 0.01 m/s (ratios 3.6 and 12.6) and 0.1 mm/s (a
    change of sign) are not taken). ``solve_curve`` takes it only on a resolved contact
    (``UNRESOLVED_LOAD_LIMIT``). Checked against 4x finer solves on 12-15 crops, pressures and
    speeds of the sample granite where it acts (every error below its estimate) and in
    tests/contact/test_spectral_ladder.py."""
    if len(mus) < 4:
        return None
    a, b, c, d = (float(m) for m in mus[-4:])
    d1, d2, d3 = b - a, c - b, d - c
    if not (d1 * d2 > 0.0 and d2 * d3 > 0.0):
        return None
    r1, r2 = d1 / d2, d2 / d3
    low, high = RICHARDSON_RATIOS
    if not (low <= r1 <= high and low <= r2 <= high):
        return None
    if max(r1, r2) > RICHARDSON_RATIO_AGREEMENT * min(r1, r2):
        return None
    scale = max(abs(d), 1e-300)
    return max(abs(d3) / (min(r1, r2) - 1.0) / scale, abs(d - float(mu_energy)) / scale, float(floor))


def solve_curve(profile, block: ViscoelasticBlock, pressure_Pa: float, speeds: Sequence[float],
                tolerance: float = 0.01, resolution: int | None = None,
                max_resolution: int = 1 << 17, workers: int = 1,
                solver_tol: float | None = None, progress=None, pool=None) -> HysteresisCurve:
    """mu(v) and the contact state at each speed, to a relative ``tolerance`` on mu.

    With ``resolution`` None the grid starts at ``default_start_resolution`` and doubles until
    every speed's ``error_estimates`` of mu (three rungs N/4, N/2, N) is <= ``tolerance`` or
    ``max_resolution`` is reached (then ``converged`` is False). Each speed stops at the first rung
    where its own estimate meets the tolerance (the same test as for the whole curve, per speed:
    on the demo's granite 1 mm/s is done at 32768 points while 0.1 mm/s needs 65536), so the
    states may differ in resolution (``resolutions``; ``resolution`` is the largest). The
    contact-area fraction converges more slowly (about 1/N: its edges jump from cell to cell; many
    small micro-contacts need 1e5 points for 1 %); its estimate is returned, not used to stop
    (except at v = 0, see ``_governing``). From the fourth rung on, a speed whose rungs have
    settled into their order, on a resolved contact, has ``richardson_estimate`` (the geometric
    tail, at least the gap to mu from the dissipated power) as its estimate instead
    (``estimate_kind``); a speed can then stop a rung earlier. A given ``resolution`` N is solved with N/4 and N/2
    once, for the estimates. ``progress(message)``, when given, hears of each rung as it starts.
    ``pool``: a process pool of ``workers`` to use (and leave open) instead of one made here."""
    t0 = time.perf_counter()
    speeds = [float(v) for v in speeds]
    solver_tol = solver_tol if solver_tol is not None else max(1e-9, 1e-3 * tolerance)
    # per speed: its states up the ladder (the last three give its estimates), the estimate after
    # each of its rungs and when each rung ran (for the ladder's record)
    history: list[list[SteadyContact]] = [[] for _ in speeds]
    estimate: list[float] = [math.inf] * len(speeds)
    area: list[float] = [math.inf] * len(speeds)
    richardson: list[bool] = [False] * len(speeds)  # the speed's last estimate is richardson_estimate's
    after: list[list[tuple[float, float]]] = [[] for _ in speeds]   # (mu estimate, area estimate)
    spans: dict[int, list[float]] = {}   # resolution -> [first start, last end] of its solves
    if resolution is not None:
        n = int(resolution)
        rungs = (max(4, n // 4), max(8, n // 2), n)
    else:
        start = default_start_resolution(profile)
        rungs = tuple(start << k for k in range(max(3, (max_resolution // start).bit_length())))
        rungs = rungs[:3] + tuple(m for m in rungs[3:] if m <= max_resolution)
    started: set[int] = set()
    stopped: set[int] = set()

    def announce(n):
        """progress hears of each resolution when its first solve starts."""
        spans.setdefault(n, [time.perf_counter() - t0, 0.0])
        if progress is not None and n not in started:
            started.add(n)
            known = [a[-1][0] for a in after] if all(len(a) >= 3 for a in after) else []
            # the speeds still climbing: one whose rung before is still computing may yet stop there
            progress(f"spectral rung {rungs.index(n) + 1}: {n} points per period, {len(speeds) - len(stopped)} "
                     "speed(s) still climbing" + (f" (estimate so far {max(known):.2g})" if known else ""))

    def solve_next(i, state):
        """Record speed i's new rung; its next job, or None when its estimate meets the tolerance."""
        history[i].append(state)
        n = state.x_m.size
        spans[n][1] = time.perf_counter() - t0
        if len(history[i]) >= 3:
            fine, middle, coarse = ([h] for h in history[i][-1:-4:-1])
            estimate[i] = error_estimates(fine, middle, coarse, "mu")[0]
            area[i] = error_estimates(fine, middle, coarse, "contact_fraction")[0]
        # four rungs in the asymptotic range, on a resolved contact: the geometric tail. Not on an
        # unresolved one: its patches of a few points are still to be resolved by later rungs,
        # which can change the order (the demo granite at 0.1 m/s: 2.2 % of the load on such
        # patches at 32768 points, rung ratios 5.9, 5.1, 7.2 up to 65536, then 1.7)
        resolved = state.unresolved_load_fraction <= UNRESOLVED_LOAD_LIMIT
        tail = None if state.speed_m_s == 0.0 or not resolved else \
            richardson_estimate([h.mu for h in history[i]], state.mu_energy, floor=0.1 * tolerance)
        richardson[i] = tail is not None
        if tail is not None:
            estimate[i] = tail
        after[i].append((estimate[i], area[i]))
        k = len(history[i])
        if k >= len(rungs) or (k >= 3 and _governing([speeds[i]], [estimate[i]], [area[i]])[0] <= tolerance):
            stopped.add(i)
            return None
        return (profile, block, pressure_Pa, speeds[i], rungs[k], solver_tol, _refined(state, rungs[k]))

    first = [(profile, block, pressure_Pa, v, rungs[0], solver_tol, None) for v in speeds]
    workers, own = min(int(workers or 1), len(speeds)), None
    if workers > 1 and pool is None:
        from labfric.processes import worker_pool

        pool = own = worker_pool(workers)
    try:
        _run_ladders(first, solve_next, pool if workers > 1 else None, workers, announce)
    finally:
        if own is not None:
            own.shutdown()
    # the ladder's record per resolution, as one rung of every speed still climbing: its span of
    # time (rungs of different speeds now overlap), and the largest estimates after it (a speed
    # that stopped earlier keeps its last)
    ladder = []
    for k, m in enumerate(r for r in rungs if r in spans):
        known = k >= 2
        ladder.append({"resolution": m, "wall_time_s": spans[m][1] - spans[m][0],
                       "speeds": sum(1 for h in history if len(h) > k),
                       "max_error_estimate": max(a[min(k, len(a) - 1)][0] for a in after) if known else None,
                       "max_area_error_estimate": max(a[min(k, len(a) - 1)][1] for a in after) if known else None})
    n = max(len(h[-1].x_m) for h in history)
    states = [h[-1] for h in history]
    return HysteresisCurve(speeds, states, n, estimate, area, ladder, tolerance,
                           max(_governing(speeds, estimate, area)) <= tolerance, time.perf_counter() - t0,
                           coarse=[[h[-2] for h in history], [h[-3] for h in history]],
                           estimate_kind=["richardson" if r else "rungs" for r in richardson])


def _governing(speeds, mu_estimate, area_estimate) -> list[float]:
    """What the ladder refines on, per speed: mu, except at v = 0 where mu is exactly 0 (an
    elastic contact loses nothing) and its estimate converges trivially; there the contact area
    (and with it the indentation) is the answer, and its estimate governs."""
    return [a if v == 0.0 else e for v, e, a in zip(speeds, mu_estimate, area_estimate)]


# ---------------------------------------------------------------------------------------------
# the thesis' energy bookkeeping
# ---------------------------------------------------------------------------------------------

def mu_from_energy(energy_J: float, normal_force_N: float, indentations: int, wavelength_m: float) -> float:
    """mu_hys = E_diss / (F_N n lambda) (thesis Eq. 107): the dissipated energy over the work of a
    unit friction coefficient along n indentations of one wavelength each."""
    if normal_force_N <= 0.0 or indentations <= 0 or wavelength_m <= 0.0:
        raise ValueError("normal force, number of indentations and wavelength must be positive")
    return float(energy_J) / (float(normal_force_N) * int(indentations) * float(wavelength_m))
