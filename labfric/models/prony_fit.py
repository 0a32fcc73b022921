"""Prony series (generalized Maxwell) fitting and interconversion: one engine for the frequency
domain (G', G''), the time domain (G(t)) and any mix of the two.

Model, in the thesis' / ABAQUS convention (physics.md section 1, thesis Eqs. 73-74, 85-86), with
the moduli G_inf = G0 g_inf and G_i = G0 g_i in Pa:
    G'(w)  = G_inf + sum_i G_i (w tau_i)^2 / (1 + (w tau_i)^2)
    G''(w) =         sum_i G_i (w tau_i)   / (1 + (w tau_i)^2)
    G(t)   = G_inf + sum_i G_i exp(-t / tau_i)
Every kernel is a function of one number, s = ln(w tau) or z = ln(t / tau), evaluated in a form that
neither overflows nor loses small terms for tau from 1e-20 to 1e20 s (and beyond):
    (wt)^2/(1+(wt)^2) = expit(2 s),  wt/(1+(wt)^2) = exp(-|s|) / (1 + exp(-2|s|)),
    exp(-t/tau) = exp(-exp(z)).
g_inf is computed as G_inf / G0, never as 1 - sum g_i (which has no digits left when g_inf is 1e-9,
thesis Table 18 L-CB40).

How a fit is made (``fit_prony``):
1. a dense, fixed, log-spaced grid of relaxation times (``dense_per_decade`` per decade) over the
   data window extended by ``extend_decades`` on both sides (relaxation times may lie beyond the
   data: the low-frequency tail of G'' and the glassy end need them); the moduli G_inf, G_i >= 0
   come from non-negative least squares (NNLS) on relative residuals (model - data) / data, all
   blocks (G', G'', G(t)) together, each block weighted so that none dominates;
2. for n terms, n starting relaxation times from the dense solution (neighbouring spikes merged
   until n remain), or, without refinement, n log-spaced over the span where it has weight;
3. refinement of the relaxation times by variable projection: Levenberg-Marquardt over ln tau,
   the moduli being the NNLS solution for the current tau at every step (so g_i >= 0 always);
   the tau stay inside the extended window; terms that end with zero modulus are dropped;
4. without a given n: candidates from 0.5 (G(t) data only: 1.5) to 3 terms per decade of that
   span; the criterion 'target' takes the smallest n whose rms relative error (the worse of the
   blocks) reaches ``target_error`` and falls back to the smallest BIC when none does; 'bic'
   takes the smallest BIC = n_obs ln(RSS / n_obs) + k ln(n_obs) (RSS of the log residuals,
   k = 2 n + 1 free numbers).

Interconversion is evaluation of the fitted series in the other domain (``interconvert``): the
relations above are exact for a Prony series, so G(t) from a frequency fit and G', G'' from a time
fit need no other approximation than the fit itself; outside the data window they are
extrapolations (the window is part of every result).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from labfric.models.viscoelastic import PronySeries, expit


KINDS = ("storage", "loss", "relaxation")
LN10 = math.log(10.0)

#: exp(z) for z above this would overflow; exp(-exp(700)) is 0 already
_EXP_LIMIT = 700.0


# --- kernels -------------------------------------------------------------------------------------

def kernels(kind: str, ln_x, ln_tau, derivative: bool = False):
    """Prony kernels K[k, i] of observation k and term i, and (if ``derivative``) dK/d(ln tau_i).

    ``kind`` 'storage' or 'loss': ``ln_x`` = ln(omega / (rad/s)); 'relaxation': ln_x = ln(t / s).
    ``ln_tau`` = ln(tau / s). Overflow-free for any finite ln_x, ln_tau.
    """
    ln_x = np.asarray(ln_x, dtype=float)
    ln_tau = np.asarray(ln_tau, dtype=float)
    if kind == "relaxation":
        u = np.exp(np.minimum(ln_x[:, None] - ln_tau[None, :], _EXP_LIMIT))
        K = np.exp(-u)
        return (K, u * K) if derivative else (K, None)
    return frequency_kernels(kind, ln_x[:, None] + ln_tau[None, :], derivative)


def frequency_kernels(kind: str, s, derivative: bool = False):
    """G' ('storage') or G'' ('loss') kernel of s = ln(omega tau), and dK/ds if ``derivative``."""
    if kind == "storage":
        K = expit(2.0 * s)
        # 1 - K loses digits only where dK/ds is below 1e-16 anyway
        return (K, 2.0 * K * (1.0 - K)) if derivative else (K, None)
    if kind == "loss":
        e = np.exp(-np.abs(s))
        e2 = e * e
        K = e / (1.0 + e2)
        # d/ds [1 / (2 cosh s)] = -tanh(s) K, tanh(s) = sign(s) (1 - e^2) / (1 + e^2)
        return (K, -np.sign(s) * (1.0 - e2) / (1.0 + e2) * K) if derivative else (K, None)
    raise ValueError(f"unknown kind {kind!r} (expected one of {', '.join(KINDS)})")


def evaluate(kind: str, x, series: PronySeries):
    """G' or G'' at angular frequencies ``x`` (rad/s), or G(t) at times ``x`` (s), in Pa."""
    x = np.asarray(x, dtype=float)
    shape = x.shape
    with np.errstate(divide="ignore"):
        ln_x = np.log(x.ravel())
    K, _ = kernels(kind, ln_x, np.log(np.asarray(series.tau, dtype=float)))
    constant = 0.0 if kind == "loss" else series.g_inf
    out = series.G0 * (constant + K @ np.asarray(series.g, dtype=float))
    return out.reshape(shape)


# --- data ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Block:
    """Observations of one kind: G'(omega), G''(omega) or G(t). ``x`` in rad/s or s, ``y`` in Pa."""

    kind: str
    x: np.ndarray
    y: np.ndarray


class ModulusData:
    """The observations a Prony series is fitted to: any mix of G', G'' and G(t) blocks."""

    def __init__(self, blocks: list[Block]):
        clean = []
        for b in blocks:
            if b.kind not in KINDS:
                raise ValueError(f"unknown kind {b.kind!r}")
            x = np.asarray(b.x, dtype=float).ravel()
            y = np.asarray(b.y, dtype=float).ravel()
            if x.shape != y.shape:
                raise ValueError(f"{b.kind}: x and y differ in length")
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(x > 0) and np.all(y > 0)):
                raise ValueError(f"{b.kind}: abscissae and moduli must be finite and positive")
            if len(x):
                clean.append(Block(b.kind, x, y))
        if not clean:
            raise ValueError("no observations")
        self.blocks = clean
        self.ln_x = [np.log(b.x) for b in clean]
        # G' and G'' measured at the same frequencies share ln(omega tau): computed once per design
        self._same_x_as_previous = [i > 0 and clean[i].x.shape == clean[i - 1].x.shape
                                    and clean[i].kind != "relaxation" and clean[i - 1].kind != "relaxation"
                                    and np.array_equal(clean[i].x, clean[i - 1].x) for i in range(len(clean))]
        self.y = np.concatenate([b.y for b in clean])
        self.ln_y = np.log(self.y)
        # each block weighs the same in the objective, whatever its number of points
        self.weight = np.concatenate([np.full(len(b.y), 1.0 / math.sqrt(len(b.y) * len(clean))) for b in clean])
        # the G_inf column: 1 for G' and G(t), 0 for G''
        self.constant = np.concatenate([np.full(len(b.y), 0.0 if b.kind == "loss" else 1.0) for b in clean])
        self.slices: dict[str, list[slice]] = {}
        start = 0
        for b in clean:
            self.slices.setdefault(b.kind, []).append(slice(start, start + len(b.y)))
            start += len(b.y)

    @classmethod
    def frequency(cls, frequency_Hz, storage_Pa, loss_Pa) -> "ModulusData":
        omega = 2.0 * math.pi * np.asarray(frequency_Hz, dtype=float)
        return cls([Block("storage", omega, np.asarray(storage_Pa, float)),
                    Block("loss", omega, np.asarray(loss_Pa, float))])

    @classmethod
    def time(cls, time_s, modulus_Pa) -> "ModulusData":
        return cls([Block("relaxation", np.asarray(time_s, float), np.asarray(modulus_Pa, float))])

    @property
    def n(self) -> int:
        return int(len(self.y))

    @property
    def kinds(self) -> list[str]:
        return list(self.slices)

    @property
    def domain(self) -> str:
        kinds = set(self.slices)
        if kinds <= {"storage", "loss"}:
            return "frequency"
        if kinds == {"relaxation"}:
            return "time"
        return "mixed"

    def ln_tau_window(self) -> tuple[float, float]:
        """ln tau range the data see directly: 1/omega over the frequency data, t over the time data."""
        lo, hi = math.inf, -math.inf
        for b, ln_x in zip(self.blocks, self.ln_x):
            if b.kind == "relaxation":
                lo, hi = min(lo, ln_x.min()), max(hi, ln_x.max())
            else:
                lo, hi = min(lo, -ln_x.max()), max(hi, -ln_x.min())
        return float(lo), float(hi)

    def ln_tau_bounds(self, extend_decades: float) -> tuple[float, float]:
        """Where relaxation times may go: the window extended by ``extend_decades`` each side, except
        below the shortest time of G(t) data, where the extension is half a decade: a term with
        tau < t_min / 3 has decayed below 4 % at every measured time, so G(t) cannot fix its modulus,
        which would then take any value and spoil G', G'' at high frequency."""
        lo, hi = math.inf, -math.inf
        ext = extend_decades * LN10
        for b, ln_x in zip(self.blocks, self.ln_x):
            if b.kind == "relaxation":
                lo = min(lo, ln_x.min() - min(ext, 0.5 * LN10))
                hi = max(hi, ln_x.max() + ext)
            else:
                lo, hi = min(lo, -ln_x.max() - ext), max(hi, -ln_x.min() + ext)
        return float(lo), float(hi)

    def design(self, ln_tau, derivative: bool = False):
        """Kernel matrix (n_obs, n_terms) of all blocks and, optionally, its d/d(ln tau)."""
        ln_tau = np.asarray(ln_tau, dtype=float)
        Ks, Ds = [], []
        s = None
        for b, ln_x, same in zip(self.blocks, self.ln_x, self._same_x_as_previous):
            if b.kind == "relaxation":
                K, D = kernels(b.kind, ln_x, ln_tau, derivative)
            else:
                if not same:
                    s = ln_x[:, None] + ln_tau[None, :]
                K, D = frequency_kernels(b.kind, s, derivative)
            Ks.append(K)
            Ds.append(D)
        if len(Ks) == 1:
            return Ks[0], Ds[0]
        K = np.vstack(Ks)
        return (K, np.vstack(Ds)) if derivative else (K, None)

    def model(self, G_inf: float, G, ln_tau) -> np.ndarray:
        K, _ = self.design(ln_tau)
        return G_inf * self.constant + K @ np.asarray(G, dtype=float)

    def relative_errors(self, G_inf: float, G, ln_tau) -> dict[str, np.ndarray]:
        """(model - data) / data per kind."""
        rel = self.model(G_inf, G, ln_tau) / self.y - 1.0
        return {kind: np.concatenate([rel[s] for s in slices]) for kind, slices in self.slices.items()}


# --- the fit -------------------------------------------------------------------------------------

@dataclass
class PronyFit:
    """A fitted Prony series and how well it fits.

    ``rms_relative_error`` / ``max_relative_error``: per kind ('storage', 'loss', 'relaxation').
    ``ln_tau_window``: ln tau range the data see; ``ln_tau_bounds``: where relaxation times were
    allowed. ``criterion``: how the number of terms was chosen; ``candidates``: every number of
    terms tried (n_terms, rms errors, BIC).
    """

    series: PronySeries
    G_inf_Pa: float
    G_Pa: np.ndarray
    tau_s: np.ndarray
    rms_relative_error: dict[str, float]
    max_relative_error: dict[str, float]
    mean_relative_error: dict[str, float]
    bic: float
    n_terms: int
    refined: bool
    iterations: int
    ln_tau_window: tuple[float, float]
    ln_tau_bounds: tuple[float, float]
    criterion: dict = field(default_factory=dict)
    candidates: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def worst_rms(self) -> float:
        return max(self.rms_relative_error.values())


def _moduli_system(data: ModulusData, K: np.ndarray) -> np.ndarray:
    """The weighted relative-residual matrix: (A x - w) is w (model / data - 1) for x = (G_inf, G_i)."""
    return np.column_stack([data.constant, K]) * (data.weight / data.y)[:, None]


def _nnls(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    # unit columns: the moduli span many decades and NNLS is not scale invariant
    norms = np.linalg.norm(A, axis=0)
    norms[norms == 0.0] = 1.0
    An = A / norms
    from scipy.optimize import nnls  # here: scipy.optimize costs 0.3 s to import, at every registry build

    try:
        x, _ = nnls(An, b, maxiter=50 * A.shape[1])
    except RuntimeError:
        # the active-set method ran out of iterations (nearly dependent columns): a bounded
        # least-squares solver reaches the same optimum more slowly but always returns
        from scipy.optimize import lsq_linear

        x = lsq_linear(An, b, bounds=(0.0, np.inf), method="bvls").x
    return x / norms


def _nnls_moduli(data: ModulusData, ln_tau) -> tuple[float, np.ndarray]:
    """G_inf and G_i >= 0 (Pa) for fixed relaxation times, minimising the weighted relative residuals."""
    K, _ = data.design(ln_tau)
    x = _nnls(_moduli_system(data, K), data.weight)
    return float(x[0]), x[1:]


def _refine(data: ModulusData, ln_tau: np.ndarray, bounds: tuple[float, float], max_iter: int,
            tolerance: float, floor_error: float = 1e-4):
    """Relaxation times by variable projection: Levenberg-Marquardt over ln tau alone, the moduli
    being, at every trial, the NNLS solution for those tau (Golub-Pereyra with Kaufman's Jacobian:
    for the residual r = A G - w, J = P_perp (dA/d ln tau) G, P_perp projecting out the columns of
    the active terms).

    Eliminating the moduli makes sums of exponentials far better conditioned than a joint fit of
    moduli and times (which crawls for hundreds of iterations on these problems) and keeps g_i >= 0
    without a change of variables. Hand-written, because scipy's least-squares wrappers cost more
    per call than the algebra of a few dozen unknowns. Stops when the cost falls by less than
    ``tolerance`` (relative) in an accepted step or by less than 0.1 % over ten accepted steps,
    or when the rms relative error is below ``floor_error`` (more iterations would only polish
    digits nobody measured).
    """
    b = data.weight
    row_scale = (data.weight / data.y)[:, None]

    def project(ln_tau):
        """Moduli, residuals and what the Jacobian needs, at relaxation times ``ln_tau``."""
        K, D = data.design(ln_tau, True)
        A = _moduli_system(data, K)
        x = _nnls(A, b)
        return x, A @ x - b, (A, D)

    def jacobian(x, parts):
        A, D = parts
        Q, _ = np.linalg.qr(A[:, x > 0])
        M = D * row_scale * x[1:]
        return M - Q @ (Q.T @ M)

    ln_tau = np.clip(np.asarray(ln_tau, dtype=float), *bounds)
    x, r, parts = project(ln_tau)
    J = jacobian(x, parts)
    cost = float(r @ r)
    history = [cost]
    lam, nu, it = 1e-3, 2.0, 0
    for it in range(1, max_iter + 1):
        # the weights make cost the mean over blocks of the mean squared relative error
        if cost < floor_error ** 2:
            break
        A = J.T @ J
        grad = J.T @ r
        diag = np.diag(A).copy()
        diag = np.maximum(diag, 1e-12 * max(diag.max(), 1e-300))
        try:
            step = np.linalg.solve(A + lam * np.diag(diag), -grad)
        except np.linalg.LinAlgError:
            lam, nu = lam * nu, nu * 2.0
            continue
        trial = np.clip(ln_tau + step, *bounds)
        x_trial, r_trial, parts_trial = project(trial)
        cost_trial = float(r_trial @ r_trial)
        if np.isfinite(cost_trial) and cost_trial < cost:
            predicted = -(2.0 * grad @ step + step @ A @ step)
            rho = (cost - cost_trial) / predicted if predicted > 0 else 1.0
            converged = (cost - cost_trial) < tolerance * cost
            ln_tau, cost, x, r = trial, cost_trial, x_trial, r_trial
            J = jacobian(x, parts_trial)
            lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            history.append(cost)
            # crawling: ten accepted steps together gained less than 0.1 % of the cost
            stalled = len(history) > 10 and history[-11] - cost < 1e-3 * cost
            if converged or stalled:
                break
        else:
            lam, nu = lam * nu, nu * 2.0
            if lam > 1e14:
                break
    return float(x[0]), x[1:], ln_tau, it


def _tidy(G: np.ndarray, ln_tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sorted by tau; terms of zero modulus dropped; terms closer than 1e-6 in ln tau merged."""
    keep = G > 0
    if not np.any(keep):
        raise ValueError("the fit found no relaxing term (every G_i is zero)")
    G, ln_tau = G[keep], ln_tau[keep]
    order = np.argsort(ln_tau)
    G, ln_tau = G[order], ln_tau[order]
    keep_G, keep_t = [G[0]], [ln_tau[0]]
    for g, t in zip(G[1:], ln_tau[1:]):
        if t - keep_t[-1] < 1e-6:
            total = keep_G[-1] + g
            keep_t[-1] = (keep_G[-1] * keep_t[-1] + g * t) / total if total > 0 else t
            keep_G[-1] = total
        else:
            keep_G.append(g)
            keep_t.append(t)
    return np.array(keep_G), np.array(keep_t)


def _series(G_inf: float, G: np.ndarray, ln_tau: np.ndarray) -> PronySeries:
    G0 = math.fsum([G_inf, *G.tolist()])
    if not G0 > 0:
        raise ValueError("the fit found no modulus (all G_i and G_inf are zero)")
    return PronySeries.from_arrays(G0, G / G0, np.exp(ln_tau), G_inf / G0)


def _assess(data: ModulusData, G_inf, G, ln_tau, n_free: int):
    rel = data.relative_errors(G_inf, G, ln_tau)
    rms = {k: float(np.sqrt(np.mean(v * v))) for k, v in rel.items()}
    mx = {k: float(np.max(np.abs(v))) for k, v in rel.items()}
    mean = {k: float(np.mean(np.abs(v))) for k, v in rel.items()}
    log_res = np.log(data.model(G_inf, G, ln_tau)) - data.ln_y
    rss = max(float(log_res @ log_res), 1e-300)
    bic = data.n * math.log(rss / data.n) + n_free * math.log(data.n)
    return rms, mx, mean, bic


def _fit_fixed(data, ln_tau, refine, bounds, max_iter, tolerance, floor_error, window, notes=None) -> PronyFit:
    iterations = 0
    if refine:
        G_inf, G, ln_tau, iterations = _refine(data, np.asarray(ln_tau, float), bounds, max_iter, tolerance,
                                               floor_error)
    else:
        G_inf, G = _nnls_moduli(data, ln_tau)
    n_asked = len(ln_tau)
    G, ln_tau = _tidy(G, np.asarray(ln_tau, float))
    notes = list(notes or [])
    if len(G) < n_asked:
        notes.append(f"{n_asked - len(G)} of {n_asked} terms came out with zero modulus (or merged) "
                     f"and were dropped: {len(G)} terms")
    n_free = (2 * len(G) if refine else len(G)) + 1
    rms, mx, mean, bic = _assess(data, G_inf, G, ln_tau, n_free)
    series = _series(G_inf, G, ln_tau)
    return PronyFit(series=series, G_inf_Pa=G_inf, G_Pa=G, tau_s=np.exp(ln_tau), rms_relative_error=rms,
                    max_relative_error=mx, mean_relative_error=mean, bic=bic, n_terms=len(G),
                    refined=refine, iterations=iterations, ln_tau_window=window, ln_tau_bounds=bounds,
                    notes=notes)


def _dense_solution(data: ModulusData, bounds: tuple[float, float], per_decade: float):
    """NNLS on a dense log grid of relaxation times: (ln tau, G) of the terms with weight."""
    n = max(2, int(math.ceil((bounds[1] - bounds[0]) / LN10 * per_decade)) + 1)
    grid = np.linspace(bounds[0], bounds[1], n)
    _, G = _nnls_moduli(data, grid)
    return grid[G > 0], G[G > 0]


def _initial_times(dense_ln_tau: np.ndarray, dense_G: np.ndarray, n_terms: int,
                   bounds: tuple[float, float]) -> np.ndarray:
    """n_terms starting relaxation times from the dense NNLS spectrum: neighbouring spikes merged
    (closest pair first, at their modulus-weighted mean ln tau) until n_terms remain, or the widest
    gaps split when the dense solution has fewer spikes. The dense solution already fits the data,
    so the refinement starts close to an optimum (about half the iterations of a plain log grid)."""
    ln_tau, G = list(map(float, dense_ln_tau)), list(map(float, dense_G))
    if not ln_tau:
        ln_tau, G = [0.5 * (bounds[0] + bounds[1])], [1.0]
    while len(ln_tau) > n_terms:
        i = int(np.argmin(np.diff(ln_tau)))
        total = G[i] + G[i + 1]
        ln_tau[i] = (G[i] * ln_tau[i] + G[i + 1] * ln_tau[i + 1]) / total
        G[i] = total
        del ln_tau[i + 1], G[i + 1]
    while len(ln_tau) < n_terms:
        if len(ln_tau) == 1:
            ln_tau = [max(bounds[0], ln_tau[0] - LN10), ln_tau[0], min(bounds[1], ln_tau[0] + LN10)][:n_terms]
            continue
        i = int(np.argmax(np.diff(ln_tau)))
        ln_tau.insert(i + 1, 0.5 * (ln_tau[i] + ln_tau[i + 1]))
    return np.array(ln_tau)


def _grid(span: tuple[float, float], n_terms: int) -> np.ndarray:
    if n_terms == 1:
        return np.array([0.5 * (span[0] + span[1])])
    return np.linspace(span[0], span[1], n_terms)


def candidate_densities(data: ModulusData) -> tuple[float, ...]:
    """Terms per decade tried by the automatic choice. Without G'' among the data (G(t) only) the
    sparse candidates are left out: a few broad exponentials fit G(t) to 0.3 % yet put ripples of
    20 % into the G'' they imply (1.5 terms per decade keep them near 1 %)."""
    if "loss" in data.kinds:
        return (0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
    return (1.5, 2.0, 2.5, 3.0)


#: a stretch of the abscissa without data wider than this (decades) leaves the series unconstrained
#: there: one Maxwell term's G'' peak is about 1.1 decades wide at half height, so inside a wider gap
#: G'' is whatever the terms on either side leave (99 % off inside a 6-decade gap)
MAX_GAP_DECADES = 1.0
#: relaxation times further than this beyond the data window are not seen by any observation
MAX_EXTEND_DECADES = 10.0


def data_gaps(data: ModulusData, min_decades: float = MAX_GAP_DECADES) -> list[tuple[str, float, float]]:
    """(kind, x_lo, x_hi) of each stretch wider than ``min_decades`` without observations of that
    kind (x in rad/s for G', G'', in s for G(t))."""
    gaps = []
    for b, ln_x in zip(data.blocks, data.ln_x):
        u = np.unique(ln_x)
        for k in np.flatnonzero(np.diff(u) > min_decades * LN10):
            gaps.append((b.kind, float(math.exp(u[k])), float(math.exp(u[k + 1]))))
    return gaps


def _gap_notes(data: ModulusData) -> list[str]:
    notes, seen = [], set()
    for kind, lo, hi in data_gaps(data):
        if kind == "relaxation":
            where, unit = (lo, hi), "s"
        else:
            where, unit = (lo / (2 * math.pi), hi / (2 * math.pi)), "Hz"
        if (where, unit) in seen:  # G' and G'' share their frequencies
            continue
        seen.add((where, unit))
        what = "G(t)" if kind == "relaxation" else "G', G''"
        notes.append(f"no data between {where[0]:.3g} and {where[1]:.3g} {unit} (a gap of "
                     f"{math.log10(hi / lo):.1f} decades): the series is not fitted there, and {what} inside the "
                     "gap are an interpolation between the terms on either side, not a measurement")
    return notes


def _check_fit_options(target_error: float, extend_decades: float) -> None:
    def number(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return math.nan

    if not 0 < number(target_error) < 1:  # NaN fails too
        raise ValueError(f"target_error = {target_error}: expected a relative error between 0 and 1 "
                         "(0.005 = 0.5 %)")
    if not 0 <= number(extend_decades) <= MAX_EXTEND_DECADES:
        raise ValueError(f"extend_decades = {extend_decades}: expected a number of decades from 0 to "
                         f"{MAX_EXTEND_DECADES:g}")


def fit_prony(data: ModulusData, n_terms: int | None = None, tau_s=None, refine: bool | None = None,
              criterion: str = "target", target_error: float = 0.005, extend_decades: float = 2.0,
              dense_per_decade: float = 16.0, max_iter: int = 100, tolerance: float = 1e-6,
              floor_error: float | None = None) -> PronyFit:
    """``_fit_prony`` with its options checked and a note for every gap in the data (``data_gaps``)."""
    _check_fit_options(target_error, extend_decades)
    fit = _fit_prony(data, n_terms=n_terms, tau_s=tau_s, refine=refine, criterion=criterion,
                     target_error=target_error, extend_decades=extend_decades,
                     dense_per_decade=dense_per_decade, max_iter=max_iter, tolerance=tolerance,
                     floor_error=floor_error)
    fit.notes = _gap_notes(data) + list(fit.notes)
    return fit


def _fit_prony(data: ModulusData, n_terms: int | None = None, tau_s=None, refine: bool | None = None,
               criterion: str = "target", target_error: float = 0.005, extend_decades: float = 2.0,
               dense_per_decade: float = 16.0, max_iter: int = 100, tolerance: float = 1e-6,
               floor_error: float | None = None) -> PronyFit:
    """Fit a Prony series to ``data`` (G', G'' and/or G(t)).

    ``n_terms``: the number of Maxwell terms; None chooses it by ``criterion`` ('target' or 'bic',
    see the module docstring). ``tau_s``: fixed relaxation times (s); then only the moduli are fitted
    (NNLS) unless ``refine`` is True. ``refine`` (default True without ``tau_s``): refine the
    relaxation times. ``target_error``: rms relative error (fraction) of the 'target' criterion.
    ``extend_decades``: how far beyond the data window relaxation times may go.
    ``floor_error``: the refinement stops once the rms relative error is below it; default 1e-4
    for G', G'' data (twenty times below the 0.2 % scatter of a good master curve) and 1e-6 when
    G(t) data are fitted, because G'' interconverted from G(t) magnifies the misfit of G(t) by
    about 1 / tan(delta).
    """
    if floor_error is None:
        floor_error = 1e-6 if "relaxation" in data.kinds else 1e-4
    if criterion not in ("target", "bic"):
        raise ValueError(f"criterion must be 'target' or 'bic', not {criterion!r}")
    window = data.ln_tau_window()
    bounds = data.ln_tau_bounds(extend_decades)
    # 2 n + 1 unknowns need clearly more observations than that
    max_terms = max(1, (data.n - 3) // 3)

    if tau_s is not None:
        tau = np.asarray(tau_s, dtype=float).ravel()
        if not (len(tau) and np.all(np.isfinite(tau)) and np.all(tau > 0)):
            raise ValueError("relaxation times must be finite and positive")
        ln_tau = np.log(tau)
        do_refine = bool(refine) if refine is not None else False
        lo, hi = min(bounds[0], ln_tau.min()), max(bounds[1], ln_tau.max())
        fit = _fit_fixed(data, ln_tau, do_refine, (lo, hi), max_iter, tolerance, floor_error, window)
        fit.criterion = {"name": "given_tau", "n_terms": len(tau)}
        return fit

    do_refine = True if refine is None else bool(refine)
    dense_ln_tau, dense_G = _dense_solution(data, bounds, dense_per_decade)
    support = ((float(dense_ln_tau.min()), float(dense_ln_tau.max())) if len(dense_ln_tau) >= 2 else bounds)

    def start(count: int) -> np.ndarray:
        # a refined fit starts from the dense spectrum; a fixed grid is log-spaced over its span
        return _initial_times(dense_ln_tau, dense_G, count, bounds) if do_refine else _grid(support, count)

    notes = []
    if n_terms is not None:
        n_terms = int(n_terms)
        if n_terms < 1:
            raise ValueError("n_terms must be at least 1")
        if n_terms > max_terms:
            notes.append(f"{n_terms} terms asked for {data.n} observations; {max_terms} used")
            n_terms = max_terms
        fit = _fit_fixed(data, start(n_terms), do_refine, bounds, max_iter, tolerance, floor_error, window,
                         notes)
        fit.criterion = {"name": "given", "n_terms": n_terms}
        return fit

    span_decades = max((support[1] - support[0]) / LN10, 1.0)
    counts = sorted({min(max_terms, max(1, int(round(d * span_decades))))
                     for d in candidate_densities(data)})
    fits: list[PronyFit] = []
    chosen = None
    for count in counts:
        fit = _fit_fixed(data, start(count), do_refine, bounds, max_iter, tolerance, floor_error, window)
        fits.append(fit)
        if criterion == "target" and fit.worst_rms <= target_error:
            chosen = fit
            break
    candidates = [{"n_terms": f.n_terms, "rms_relative_error": dict(f.rms_relative_error), "bic": f.bic}
                  for f in fits]
    if chosen is not None:
        chosen.criterion = {"name": "target", "target_error": target_error,
                            "rule": "smallest number of terms whose rms relative error (worst of G', G'', "
                                    "G(t)) reaches target_error"}
    else:
        chosen = min(fits, key=lambda f: f.bic)
        rule = "smallest BIC = n ln(RSS/n) + k ln n over the candidates (k = 2 n_terms + 1)"
        if criterion == "target":
            rule = (f"no candidate reached target_error = {target_error:g} (largest tried: {counts[-1]} terms); "
                    + rule)
        chosen.criterion = {"name": "bic" if criterion == "bic" else "target->bic",
                            "target_error": target_error, "rule": rule}
    chosen.candidates = candidates
    return chosen


# --- interconversion -----------------------------------------------------------------------------

def interconvert(series: PronySeries, *, omega=None, t=None) -> dict[str, np.ndarray]:
    """The other domain's moduli of a fitted series: G'(omega), G''(omega), tan delta at ``omega``
    (rad/s) and/or G(t) at ``t`` (s), in Pa (exact for a Prony series)."""
    out = {}
    if omega is not None:
        out["storage"] = evaluate("storage", omega, series)
        out["loss"] = evaluate("loss", omega, series)
        out["tan_delta"] = out["loss"] / out["storage"]
    if t is not None:
        out["relaxation"] = evaluate("relaxation", t, series)
    return out


def window_grid(ln_lo: float, ln_hi: float, per_decade: int = 10) -> np.ndarray:
    """Log-spaced points from exp(ln_lo) to exp(ln_hi), ``per_decade`` per decade."""
    n = max(2, int(math.ceil((ln_hi - ln_lo) / LN10 * per_decade)) + 1)
    return np.exp(np.linspace(ln_lo, ln_hi, n))
