"""Steady sliding by finite elements in the substrate's frame, on a mesh graded towards the
contact (issue 21): the FE method for narrow contacts on a periodic block.

Why a second FE scheme
----------------------
The time-domain solver (``labfric.contact.fe``) works in the rubber's frame: the contact sweeps
the whole contact face once per period, so the face needs the same fine elements everywhere and
time steps of a fraction of an element. A contact 1/100 of the period wide then needs thousands
of elements per period and thousands of steps (Hunter's cylinder on main: 47 % off at 64 elements
per period after 45 s). In the substrate's frame the periodic steady state is stationary: the
contact stays where the substrate's tips are and the rubber flows through the mesh at the speed v.
The mesh can then be fine where the contact is and coarse elsewhere, and there is no time
stepping at all: the steady state is one linear system per contact set.

Problem (the same as ``contact.fe``'s periodic block and as ``contact.spectral``)
--------------------------------------------------------------------------------
Plane strain, small strain, a shear Prony series (G0, g_i, tau_i, g_inf) with an elastic bulk
modulus K (K = inf for nu = 1/2), a block of height H bonded to a rigid back at y = H, periodic in
x over one substrate period L, pressed with the nominal pressure p0 onto the rigid substrate
z(x); frictionless unilateral contact on y = 0 (small-slope theory: vertical forces only). The
rubber moves in +x at speed v relative to the substrate (physics.md section 5; the sign
convention of ``contact.spectral``): a material point at X is at x = X + v t, so the material time
derivative is v d/dx and a point's history lies upstream (smaller x, periodically).

Discretisation
--------------
Q2/Q1 Taylor-Hood quadrilaterals (inf-sup stable, locking-free up to nu = 1/2) on a tensor-product
mesh. In x, with one contact in the estimate, the mesh is fitted to it (``fitted_positions``):
``per_contact`` equal elements between its two edges (the spectral estimate's square-root
edges), so that both edges are nodes, growing geometrically by ``growth`` away from it up to
``h_max``; with several contacts it is graded towards all of them (``graded_positions``). In y it
starts at ``h`` on the contact face and grows by ``growth`` with depth. 3 x 3 Gauss points per
element, so on a tensor mesh the quadrature points lie on horizontal lines y = const: the
streamlines of the rubber's flow.

Viscoelasticity along the streamlines: arm i carries the deviatoric stress h_i = 2 G0 g_i dev(q_i),
q_i an internal strain, dq/dt + q / tau_i = d eps/dt with d/dt = v d/dx, integrated between
consecutive quadrature points k-1 -> k of a line: q_k = a_k q_{k-1} + r_k, a_k = exp(-dt_k / tau_i),
dt_k = (x_k - x_{k-1}) / v (periodically), r_k exact for the quadratic strain of the elements
(``quadratic_arm_weights``; the jumps of the C0 strain at element edges weighted by the share
v tau / (v tau + h) of an arm that remembers them). The stress is
2 G0 g_inf dev eps + sum_i h_i. The recurrence's periodic closure (the steady state) is exact:
one sweep along each line from zero, then the homogeneous solution prod a_k times the closure
constant. As unknowns of a sparse system the q_i made SuperLU fill 1e8 entries (30 s for one
rung), so they are eliminated instead: the displacement-pressure system K_ve x = f (q_i(u) applied
by the line sweeps, not symmetric) is solved by GMRES, right-preconditioned with the LU of the same
form with each arm's local part only (q_k ~ b_k eps_k: the instantaneous stiffness of the
time-domain method with the step dt_k, a modulus per quadrature point); 10-40 iterations.

Contact: a primal-dual active set iteration (a semi-smooth Newton method on min(f, c gap)) from
the face nodes loaded in the estimate; each set A is one linear solve of K_ve x = S_A^T f_A,
u_y(A) - d = z_A, sum f_A = p0 L by the same GMRES, warm-started from the last set's solution,
whose preconditioner adds the dense compliance of the active nodes under the local stiffness
(one LU solve per node, when it first joins). It stops when the set repeats with no face node
below the substrate; a set that cycles is a RuntimeError.

Outputs: mu = sum_j f_j z'(x_j) / (p0 L) (the pressure on the slopes); the cross-check mu from
the dissipated power, sum_q w_q sum_i h_i : h_i / (2 eta_i) / (p0 L v), eta_i = G0 g_i tau_i; the
contact fraction (the tributary lengths of the loaded nodes); the mean depth of the surface below
the tip plane; the dissipation density by depth (rows of the mesh).

The contact estimate comes first from the spectral method at 4096 points per period
(``contact.spectral.solve_steady_contact``, at the speed and at rest): its loaded intervals,
widened by ``margin`` of their width, are where the mesh is fine, and the loaded ones at the
speed (their edges between grid points from the square-root law, ``_refined_runs``) are the
first active set; the narrowest sets ``h``; a lone contact narrower than half the period is the
interval the mesh is fitted to. The FE result does not depend on it beyond the mesh:
a contact outside the estimate is found by the active set's gap test.

Measured (bench fe, Hunter's cylinder at v tau / a0 = 0.009, where mu is a small asymmetry of a
large pressure): with the mesh graded about the tip instead of fitted, mu moved from +1.4 % to
-4.8 % as h changed by 6 % (the contact edges crossing nodes); with the linear arm update it
converged at first order. Fitted, with the quadratic update: -3.8, -1.2, -0.24 % at 8, 16, 32
elements across the contact (the dissipation's mu +1.1, +0.5, +0.2 %).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import sparse

from labfric.contact.fe_common import (FESliding, _graded_heights, contact_face, dissipation_by_depth,
                                       prony_for_time_domain, reduce_dofs)

__all__ = ["SteadyMesh", "SteadyResolution", "graded_positions", "contact_intervals", "solve_fe_steady"]

# the 3-D deviator of a plane strain (xx, yy, tensor xy) as a quadratic form: A : dev B
_DEV = np.array([[2.0 / 3.0, -1.0 / 3.0, 0.0], [-1.0 / 3.0, 2.0 / 3.0, 0.0], [0.0, 0.0, 2.0]])


@dataclass(frozen=True)
class SteadyResolution:
    """A rung of the steady FE ladder: ``per_contact`` elements across the narrowest contact of
    the estimate, element sizes growing by ``growth`` away from the contact and with depth, at
    most ``period / max_fraction`` wide."""

    per_contact: int = 16
    growth: float = 1.25
    max_fraction: int = 16

    @staticmethod
    def rung(per_contact: int) -> "SteadyResolution":
        """The ladder's rung: the excess of the growth over 1 falls as 1/sqrt(per_contact) (1.5 at
        8, 1.35 at 16, 1.25 at 32), so that each rung refines everywhere (in x, in depth and away
        from the contact) while the elements far from the contact, where the field is smooth, stay
        few: the element count grows about as per_contact, not its square."""
        n = int(per_contact)
        return SteadyResolution(n, 1.0 + 1.4 / math.sqrt(n), max(8, n))

    def describe(self) -> dict:
        return {"scheme": "steady", "elements_per_contact": self.per_contact, "growth": self.growth,
                "max_element_fraction_of_period": 1.0 / self.max_fraction}


def graded_positions(length: float, intervals: list[tuple[float, float]], h: float, growth: float,
                     h_max: float) -> np.ndarray:
    """Node positions 0 = x_0 < ... < x_n = length: spacing ``h`` inside the ``intervals`` (periodic,
    in [0, length)), growing by ``growth`` per element with the distance from them, at most
    ``h_max``; rescaled to end at ``length``."""
    starts = np.array([a for a, _ in intervals], dtype=float)
    ends = np.array([b for _, b in intervals], dtype=float)

    def distance(x):
        # periodic distance to the nearest interval (0 inside one)
        d = np.inf
        for a, b in zip(starts, ends):
            for shift in (-length, 0.0, length):
                lo, hi = a + shift, b + shift
                d = min(d, 0.0 if lo <= x <= hi else min(abs(x - lo), abs(x - hi)))
        return d

    xs = [0.0]
    x = 0.0
    slope = _slope(growth)
    while x < length * (1.0 - 1e-12):
        # the size at the element's midpoint (one fixed-point pass) keeps the growth ratio even
        step = min(h_max, h + slope * distance(x))
        step = min(h_max, h + slope * distance(x + 0.5 * step))
        x += step
        xs.append(x)
    out = np.array(xs)
    if len(out) > 2 and out[-1] - length > 0.5 * (out[-1] - out[-2]):
        out = out[:-1]      # the last element would be less than half its size: drop its node
    return out * (length / out[-1])


def contact_intervals(profile, block, pressure_Pa: float, speed_m_s: float, points: int = 4096,
                      margin: float = 0.25):
    """(loaded intervals widened by ``margin`` of their width, the narrowest loaded width at the
    speed, the loaded intervals at the speed, the spectral state) from the spectral method at ``points`` per period at the speed
    and at rest (the relaxed contact, the widest): the mesh is fine over both."""
    from labfric.contact.spectral import solve_steady_contact

    period = float(profile.period_m)
    states = [solve_steady_contact(profile, block, pressure_Pa, speed_m_s, points, tol=1e-6)]
    if speed_m_s > 0.0:
        states.append(solve_steady_contact(profile, block, pressure_Pa, 0.0, points, tol=1e-6))
    dx = period / points
    intervals = []
    for s in states:
        intervals += _runs(np.asarray(s.pressure_Pa) > 0.0, dx, period)
    at_speed = _refined_runs(np.asarray(states[0].pressure_Pa), dx)
    narrowest = min(b - a for a, b in at_speed)
    padded = [((a - margin * (b - a)) % period, (a - margin * (b - a)) % period + (1.0 + 2.0 * margin) * (b - a))
              for a, b in intervals]
    return _merge(padded, period), narrowest, at_speed, states[0]


def _runs(loaded: np.ndarray, dx: float, period: float) -> list[tuple[float, float]]:
    """The loaded runs of a periodic grid as intervals (start in [0, period)), one grid point
    wider on each side (the grid resolves an edge to a point)."""
    points = loaded.size
    if loaded.all():
        return [(0.0, period)]
    first_free = int(np.argmin(loaded))
    out, start = [], None
    for i in np.roll(np.arange(points), -first_free):
        if loaded[i] and start is None:
            start = i
        elif not loaded[i] and start is not None:
            out.append((start, i))
            start = None
    if start is not None:
        out.append((start, first_free))
    return [(a * dx - dx, a * dx + ((b - a) % points) * dx + dx) for a, b in out]


def _refined_runs(p: np.ndarray, dx: float) -> list[tuple[float, float]]:
    """The loaded runs of a periodic grid as intervals (start in [0, period), end possibly beyond)
    with their edges between grid points, from the square-root pressure of a contact edge
    (``contact.spectral.edge_offset``): the edges the fitted mesh puts its nodes on."""
    from labfric.contact.spectral import contact_runs, edge_offset

    if (p > 0.0).all():
        return [(0.0, p.size * dx)]
    start = int(np.argmin(p > 0.0))
    q = np.roll(p, -start)
    out = []
    for a, b in contact_runs(p):
        if b == a:
            lo, hi = a - 0.5, a + 0.5
        else:
            lo, hi = a - edge_offset(q[a], q[a + 1]), b + edge_offset(q[b], q[b - 1])
        lo = (lo + start) * dx
        shift = math.floor(lo / (p.size * dx)) * p.size * dx
        out.append((lo - shift, (hi + start) * dx - shift))
    return out


def _merge(intervals, period):
    """Overlapping intervals (start in [0, period), end possibly beyond) joined."""
    intervals = sorted(intervals)
    out = []
    for a, b in intervals:
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    if len(out) > 1 and out[-1][1] - period >= out[0][0]:
        a, b = out.pop()
        out[0] = (a - period, max(out[0][1], b - period))
    if out and out[-1][1] - out[0][0] >= period:
        return [(0.0, period)]
    return out


@dataclass
class SteadyMesh:
    """The graded periodic block: strain operators at the quadrature points, the streamlines and
    the contact face."""

    length_m: float
    height_m: float
    n_u: int
    n_p: int
    E: tuple                    # (Exx, Eyy, Exy) sparse (n_q, n_u), tensor shear strain
    Pq: sparse.csr_matrix       # (n_q, n_p)
    weights: np.ndarray         # (n_q,)
    xq: np.ndarray              # (n_q,) x of the quadrature points
    upstream: np.ndarray        # (n_q,) the previous quadrature point on the same streamline
    dx_up: np.ndarray           # (n_q,) its distance upstream (m, > 0)
    lines: np.ndarray           # (n_lines, per_line) the quadrature points of each streamline in flow order
    contact: np.ndarray         # reduced u_y unknowns of the face, sorted by x
    contact_x: np.ndarray
    contact_w: np.ndarray
    centroid_y: np.ndarray
    row_edges_y: np.ndarray
    n_elements: int
    columns: int
    rows: int
    smallest_m: float
    column_edges_x: np.ndarray | None = None   # (columns + 1,) the element edges in x (mesh frame)

    @property
    def n_dofs(self) -> int:
        return self.n_u + self.n_p


def _slope(growth: float) -> float:
    """The size's slope c against the distance (size = h + c d) whose consecutive elements grow by
    ``growth``: s_(k+1) - s_k = c (s_k + s_(k+1)) / 2 gives c = 2 (g - 1) / (g + 1)."""
    return 2.0 * (growth - 1.0) / (growth + 1.0)


def symmetric_positions(length: float, half_width: float, h: float, growth: float, h_max: float) -> np.ndarray:
    """Node positions over [0, length] mirror-symmetric about length / 2: spacing ``h`` within
    ``half_width`` of the centre, growing by ``growth`` per element beyond, at most ``h_max``. On
    a mesh symmetric about a tip the symmetric (elastic) part of the pressure exerts no
    tangential force, so the small asymmetry that is the friction at low speed is not swamped by
    the discretisation error of the symmetric part."""
    half = 0.5 * length
    xs, x = [0.0], 0.0
    slope = _slope(growth)
    while x < half * (1.0 - 1e-12):
        step = min(h_max, h + slope * max(0.0, x - half_width))
        step = min(h_max, h + slope * max(0.0, x + 0.5 * step - half_width))
        x += step
        xs.append(x)
    out = np.array(xs)
    if len(out) > 2 and out[-1] - half > 0.5 * (out[-1] - out[-2]):
        out = out[:-1]
    out *= half / out[-1]
    out[-1] = half
    x = np.concatenate([half - out[::-1], half + out[1:]])
    x[0], x[-1] = 0.0, length
    return x


def fitted_positions(length: float, lo: float, hi: float, n: int, growth: float, h_max: float) -> np.ndarray:
    """Node positions over one period [lo - G, hi + G], G = (length - (hi - lo)) / 2: ``n`` equal
    elements over the contact [lo, hi], so that its two edges are nodes, growing by ``growth`` per
    element on both sides away from it (mirror images of each other), at most ``h_max``.

    Why the edges on nodes: at low speed mu is a small asymmetry of a large pressure, and a node
    set that resolves the contact's edges only to a node spacing moves mu by several % as an edge
    crosses a node (Hunter at v tau / a0 = 0.009, 16 elements across the contact: +1.4 % to -4.8 %
    as h changes by 6 %); on the fitted mesh the error falls smoothly with n."""
    h = (hi - lo) / n
    gap = 0.5 * (length - (hi - lo))
    side = symmetric_positions(2.0 * gap, 0.0, h, growth, h_max)
    side = side[side.size // 2:] - gap                               # 0 .. gap, graded from h
    inner = np.linspace(lo, hi, n + 1)
    return np.concatenate([lo - side[::-1], inner[1:-1], hi + side]) - (lo - gap)


def build_steady_mesh(length: float, height: float, intervals, h: float, growth: float, h_max: float,
                      centre: float | None = None, fitted: tuple[float, float, int] | None = None) -> SteadyMesh:
    """The graded block over one period. With ``centre`` (a tip, one contact interval) the mesh
    is symmetric about it (``symmetric_positions``) and its x runs from centre - length/2;
    otherwise from 0, graded towards every interval (``graded_positions``)."""
    from skfem import Basis, ElementQuad1, ElementQuad2, ElementVector, MeshQuad

    offset = 0.0
    if fitted is not None:
        lo, hi, n = fitted
        x = fitted_positions(length, lo, hi, n, growth, h_max)
        offset = lo - 0.5 * (length - (hi - lo))
    elif centre is not None and len(intervals) == 1:
        a, b = intervals[0]
        offset = centre - 0.5 * length
        half_width = max(centre - a, b - centre, 0.0)
        x = symmetric_positions(length, half_width, h, growth, h_max)
    else:
        x = graded_positions(length, intervals, h, growth, h_max)
    y = _graded_heights(height, h, growth)
    mesh = MeshQuad.init_tensor(x, y)
    element = ElementVector(ElementQuad2())
    ub = Basis(mesh, element, intorder=4)          # 3 x 3 Gauss points
    pb = ub.with_element(ElementQuad1())
    comp = np.empty(ub.N, dtype=int)
    for dofs in (ub.nodal_dofs, ub.facet_dofs, ub.interior_dofs):
        comp[dofs[0]] = 0
        comp[dofs[1]] = 1
    locs = ub.doflocs
    tol = 1e-9 * max(length, height)
    fixed = np.abs(locs[1] - height) < tol
    u_index, n_u = reduce_dofs(locs, fixed, comp, length, tol, True)
    p_index, n_p = reduce_dofs(pb.doflocs, None, np.zeros(pb.N, dtype=int), length, tol, True)

    n_el, n_qp = mesh.t.shape[1], ub.X.shape[1]
    n_q = n_el * n_qp
    rows = np.arange(n_q).reshape(n_el, n_qp)
    parts = {"xx": [], "yy": [], "xy": []}
    for j, phi in enumerate(ub.basis):
        grad = phi[0].grad
        cols = u_index[ub.element_dofs[j]]
        ok = cols >= 0
        r, c = rows[ok].ravel(), np.repeat(cols[ok], n_qp)
        parts["xx"].append((grad[0, 0][ok].ravel(), r, c))
        parts["yy"].append((grad[1, 1][ok].ravel(), r, c))
        parts["xy"].append((0.5 * (grad[0, 1] + grad[1, 0])[ok].ravel(), r, c))

    def gather(items, n_cols):
        return sparse.csr_matrix((np.concatenate([p[0] for p in items]),
                                  (np.concatenate([p[1] for p in items]), np.concatenate([p[2] for p in items]))),
                                 shape=(n_q, n_cols))

    E = tuple(gather(parts[k], n_u) for k in ("xx", "yy", "xy"))
    pparts = [(np.asarray(phi[0]).ravel(), rows.ravel(), np.repeat(p_index[pb.element_dofs[j]], n_qp))
              for j, phi in enumerate(pb.basis)]
    Pq = gather(pparts, n_p)
    coords = ub.mapping.F(ub.X)                    # (2, n_el, n_qp)
    xq, yq = coords[0].ravel(), coords[1].ravel()
    upstream, dx_up, lines = _streamlines(xq, yq, length, tol)

    contact, cx, cw, _ = contact_face(mesh, locs, comp, tol, u_index, n_u, element=element)
    cx = cx + offset                               # the substrate's x of the face nodes
    centroid_y = np.repeat(mesh.p[1, mesh.t].mean(axis=0), n_qp)
    return SteadyMesh(length, height, n_u, n_p, E, Pq, ub.dx.ravel().copy(), xq, upstream, dx_up, lines, contact, cx, cw,
                      centroid_y, y, n_el, x.size - 1, y.size - 1, float(np.min(np.diff(x))), x.copy())


def _streamlines(xq: np.ndarray, yq: np.ndarray, length: float, tol: float):
    """(for each quadrature point the previous one on its line y = const (periodic in x), the
    distance to it, the lines as rows of quadrature point indices sorted by x)."""
    key = np.round(yq / tol).astype(np.int64)
    order = np.lexsort((xq, key))
    k_sorted = key[order]
    starts = np.r_[0, np.nonzero(np.diff(k_sorted))[0] + 1]
    ends = np.r_[starts[1:], order.size]
    upstream = np.empty(order.size, dtype=int)
    dx_up = np.empty(order.size)
    if np.unique(ends - starts).size != 1:
        raise ValueError("streamlines of different lengths: the mesh is not a tensor mesh")
    lines = order.reshape(starts.size, -1)
    for line in lines:
        prev = np.roll(line, 1)
        upstream[line] = prev
        d = xq[line] - xq[prev]
        d[0] += length
        dx_up[line] = d
    if not (dx_up > 0.0).all():
        raise ValueError("two quadrature points at the same place on a streamline: the mesh is not a tensor mesh")
    return upstream, dx_up, lines


class _SteadyOperator:
    """The steady viscoelastic stiffness on the displacement-pressure unknowns, K_ve x = K_inf x +
    sum_i 2 G_i int dev(q_i(u)) : eps(w), the internal strains q_i eliminated by the periodic line
    recurrence (``_line_solve``), and its preconditioner: the LU of the same form with each arm's
    local part b_k eps_k only (the instantaneous stiffness of the time-domain method with the
    step dt_k = dx_k / v, a per-point modulus G0 (g_inf + sum_i g_i b_ik))."""

    def __init__(self, m: SteadyMesh, G0: float, g: np.ndarray, tau: np.ndarray, g_inf: float, bulk: float,
                 speed: float):
        from scipy.sparse.linalg import splu

        self.m = m
        n_q = m.weights.size
        Exx, Eyy, Exy = m.E
        self.strain = sparse.vstack([Exx, Eyy, Exy]).tocsr()         # (3 n_q, n_u)
        x = m.dx_up[None, :] / (speed * tau[:, None])                 # (arms, n_q)
        self.a = np.exp(-x)
        self.b = -np.expm1(-x) / x
        # the arms' inputs r_k: exact for the strain of the elements (quadratic along a line),
        # with its jumps at element edges (``quadratic_arm_weights``)
        self.stencil, self.weights = quadratic_arm_weights(m, speed * tau)
        self.two_G = 2.0 * G0 * g                                      # (arms,)
        self.line = m.lines                                            # (n_lines, per_line) qp indices
        local = G0 * (g_inf + self.two_G @ self.b / (2.0 * G0))        # (n_q,) instantaneous modulus
        W = m.weights
        div = Exx + Eyy
        Wl = sparse.diags(2.0 * local * W)
        A = Exx.T @ Wl @ Exx + Eyy.T @ Wl @ Eyy + 2.0 * (Exy.T @ Wl @ Exy) - (div.T @ Wl @ div) / 3.0
        Wd = sparse.diags(W)
        B = -(m.Pq.T @ Wd @ div)
        C = sparse.csr_matrix((m.n_p, m.n_p)) if math.isinf(bulk) else -(m.Pq.T @ Wd @ m.Pq) / bulk
        self.lu = splu(sparse.bmat([[A, B.T], [B, C]], format="csc"), permc_spec="COLAMD")
        # the relaxed part and the pressure coupling, exact
        Wi = sparse.diags(2.0 * G0 * g_inf * W)
        A_inf = Exx.T @ Wi @ Exx + Eyy.T @ Wi @ Eyy + 2.0 * (Exy.T @ Wi @ Exy) - (div.T @ Wi @ div) / 3.0
        self.K_inf = sparse.bmat([[A_inf, B.T], [B, C]], format="csr")
        # nodal load of a plane tensor field (xx, yy, xy) at the quadrature points: int dev(s) : eps(w)
        D = _DEV
        WE = [E.T @ Wd for E in m.E]
        self.load = sparse.hstack([sum(D[r][c] * WE[r] for r in range(3) if D[r][c]) for c in range(3)]).tocsr()
        self.n = m.n_u + m.n_p

    def arms(self, u: np.ndarray) -> np.ndarray:
        """q_i at the quadrature points, (arms, 3, n_q, cols), for displacements u (n_u, cols)."""
        m = self.m
        n_q = m.weights.size
        e = (self.strain @ u).reshape(3, n_q, -1)
        r = np.einsum("ajq,cjqk->acqk", self.weights, e[:, self.stencil])   # (arms, 3, n_q, cols)
        return _line_solve(self.a, r, self.line)

    def apply(self, x: np.ndarray) -> np.ndarray:
        """K_ve x for x (n, cols)."""
        m = self.m
        n_q = m.weights.size
        y = self.K_inf @ x
        q = self.arms(x[:m.n_u])
        stress = np.tensordot(self.two_G, q, axes=(0, 0))              # (3, n_q, cols)
        y[:m.n_u] += self.load @ stress.reshape(3 * n_q, -1)
        return y


def _relaxation_moments(t0: np.ndarray, t1: np.ndarray, ell: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(int e^(-t/ell) dt, int t e^(-t/ell) dt) over [t1, t0], 0 <= t1 <= t0, without cancellation for
    ell much longer or much shorter than the interval (the factor 1 - e^(-z) (1 + z) by its series
    for small z)."""
    z = (t0 - t1) / ell
    decay = np.exp(-t1 / ell)
    one = -np.expm1(-z)
    series = sum((-1.0) ** n * (n - 1) / math.factorial(n) * z ** n for n in range(2, 11))
    phi = np.where(z < 0.05, series, one - z * np.exp(-z))
    return ell * decay * one, decay * (t1 * ell * one + ell * ell * phi)


def _lagrange(nodes: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quadratic Lagrange basis through ``nodes`` (..., 3): (L_m(s), and L_m'(s) = alpha_m + beta_m s
    as alpha, beta), each (..., 3)."""
    value, alpha, beta = [], [], []
    for m in range(3):
        a, b = [nodes[..., n] for n in range(3) if n != m]
        denominator = (nodes[..., m] - a) * (nodes[..., m] - b)
        value.append((s - a) * (s - b) / denominator)
        alpha.append(-(a + b) / denominator)
        beta.append(2.0 / denominator)
    return np.stack(value, -1), np.stack(alpha, -1), np.stack(beta, -1)


def quadratic_arm_weights(m: SteadyMesh, relaxation_lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inputs of the arms' line recurrence q_k = a_k q_(k-1) + r_k, r_k = sum_j w_jk eps(s_jk):
    the solution of dq/dx + q / ell = d eps/dx (ell = v tau_i, the relaxation length) between
    consecutive quadrature points for the strain of the elements themselves. Along a streamline
    (y = const) of a rectangular Q2 element the strain is a polynomial of degree 2 in x, fixed by
    its values at the element's three Gauss points, so inside an element
    r_k = int_(x_(k-1))^(x_k) e^(-(x_k - s)/ell) eps'(s) ds is exact in closed form
    (``_relaxation_moments``), whatever ell / h.

    Why not the linear interpolation between Gauss points (thesis Eq. 79-84, ``contact.fe``): when
    ell is shorter than their spacing it is a backward difference, first order in the element size:
    on Hunter's cylinder at v tau / a0 = 0.009 (ell = 1 um, 7 um elements) mu from the dissipation
    was +3.2, +1.7, +0.9 % at 8, 16, 32 elements across the contact.

    At an element edge X the C0 elements' strain jumps by J (an O(h^2) artefact: the continuum's
    strain is continuous). An arm that remembers the edge over many elements (ell >> h) must see J,
    or the strain it integrates drifts from the element strains; an arm with ell << h sees J as a
    spike e^(-(x - X)/ell) that the Gauss points (0.11 h from the edge) sample badly (fed in full,
    the dissipation's mu stalled at +0.7 % at 8-32 elements at 1 mm/s above). So J enters with the
    share ell / (ell + h), 1 for long memories and ell / h for short ones; measured on Hunter's
    cylinder, mu from the force and from the dissipation then converge from both sides at 1 mm/s
    (-0.24 % and +0.19 % at 32 elements) and agree within 0.2 % at 16 elements at 100 mm/s.
    Returns (stencil (6, n_q): the Gauss points of the own element and of the one upstream on the
    same line, weights (arms, 6, n_q))."""
    lines, X, L = m.lines, np.asarray(m.column_edges_x, dtype=float), m.length_m
    per = lines.shape[1]
    columns = X.size - 1
    if per != 3 * columns:
        raise ValueError("a streamline does not hold three Gauss points per element column")
    xs = m.xq[lines]
    if not np.allclose(xs, xs[0], rtol=0.0, atol=1e-9 * L):
        raise ValueError("the streamlines' quadrature points are not aligned: the mesh is not a tensor mesh")
    own = xs[0].reshape(columns, 3)                                  # Gauss x per column
    up = np.roll(own, 1, axis=0)
    up[0] -= L                                                       # the column upstream, periodically
    ell = np.asarray(relaxation_lengths, dtype=float)[:, None]       # (arms, 1)
    weights = np.zeros((ell.shape[0], 6, columns, 3))
    for j in range(3):
        xk = own[:, j]
        start = own[:, j - 1] if j else X[:-1]                       # the interval in the own element
        _, alpha, beta = _lagrange(own, xk)
        E0, E1 = _relaxation_moments(xk - start, np.zeros_like(xk), ell)
        weights[:, 3:, :, j] = np.moveaxis((alpha + beta * xk[:, None]) * E0[..., None] - beta * E1[..., None], -1, 1)
        if j == 0:                                                   # the edge X_c: the jump and the upstream piece
            value_own, _, _ = _lagrange(own, X[:-1])
            value_up, alpha_u, beta_u = _lagrange(up, X[:-1])
            E0, E1 = _relaxation_moments(xk - up[:, 2], xk - X[:-1], ell)
            # the jump, weighted by the share ell / (ell + h) of an arm that remembers it (see the docstring)
            size = 0.5 * (np.diff(X) + np.roll(np.diff(X), 1))
            kernel = (ell / (ell + size) * np.exp(-(xk - X[:-1]) / ell))[..., None]   # (arms, columns, 1)
            weights[:, 3:, :, 0] += np.moveaxis(kernel * value_own, -1, 1)
            weights[:, :3, :, 0] = np.moveaxis((alpha_u + beta_u * xk[:, None]) * E0[..., None]
                                               - beta_u * E1[..., None] - kernel * value_up, -1, 1)
    stencil_line = np.empty((6, columns, 3), dtype=int)
    idx = np.arange(per).reshape(columns, 3)
    for n in range(3):
        stencil_line[n] = np.roll(idx, 1, axis=0)[:, n][:, None]
        stencil_line[3 + n] = idx[:, n][:, None]
    stencil = np.empty((6, m.weights.size), dtype=int)
    out = np.zeros((ell.shape[0], 6, m.weights.size))
    flat = stencil_line.reshape(6, per)
    for row in lines:
        stencil[:, row] = row[flat]
        out[:, :, row] = weights.reshape(ell.shape[0], 6, per)
    return stencil, out


def _line_solve(a: np.ndarray, r: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """The periodic recurrence q_k = a_k q_{k-1} + r_k along each streamline (rows of ``lines``,
    in flow order), for a (arms, n_q) and r (arms, 3, n_q, cols): one sweep from zero, then the
    periodic closure q_k += c prod_{l <= k} a_l, c = q_end / (1 - prod a)."""
    A = a[:, lines]                                                   # (arms, n_lines, per)
    R = r[:, :, lines]                                                # (arms, 3, n_lines, per, cols)
    per = lines.shape[1]
    Q = np.empty_like(R)
    P = np.empty_like(A)
    q = R[:, :, :, 0]
    p = A[:, :, 0]
    Q[:, :, :, 0], P[:, :, 0] = q, p
    for k in range(1, per):
        q = A[:, None, :, k, None] * q + R[:, :, :, k]
        p = p * A[:, :, k]
        Q[:, :, :, k], P[:, :, k] = q, p
    closure = Q[:, :, :, -1] / (1.0 - P[:, None, :, -1, None])
    Q += closure[:, :, :, None] * P[:, None, :, :, None]
    out = np.empty_like(r)
    out[:, :, lines] = Q
    return out


def _block_gmres(apply, precondition, rhs: np.ndarray, tol: float, max_iter: int) -> np.ndarray:
    """GMRES with right preconditioning, each column of ``rhs`` its own Krylov space (the matrix
    products batched), without restarts; RuntimeError when a column misses ``tol`` (relative
    residual) after ``max_iter`` iterations."""
    n, cols = rhs.shape
    beta = np.linalg.norm(rhs, axis=0)
    beta[beta == 0.0] = 1.0
    V = [rhs / beta]
    H = np.zeros((max_iter + 1, max_iter, cols))
    Z = []
    for j in range(max_iter):
        z = precondition(V[j])
        Z.append(z)
        w = apply(z)
        for i in range(j + 1):                                        # modified Gram-Schmidt
            h = np.einsum("nc,nc->c", V[i], w)
            H[i, j] = h
            w -= V[i] * h
        H[j + 1, j] = np.linalg.norm(w, axis=0)
        V.append(w / np.where(H[j + 1, j] > 0.0, H[j + 1, j], 1.0))
        # the residual of each column's least-squares problem
        res, ys = [], []
        for c in range(cols):
            e1 = np.zeros(j + 2)
            e1[0] = beta[c]
            y, *_ = np.linalg.lstsq(H[:j + 2, :j + 1, c], e1, rcond=None)
            ys.append(y)
            res.append(np.linalg.norm(H[:j + 2, :j + 1, c] @ y - e1) / beta[c])
        if max(res) < tol:
            break
    else:
        raise RuntimeError(f"the steady FE's GMRES reached {max_iter} iterations at a relative residual {max(res):.2g}")
    x = np.zeros_like(rhs)
    for c in range(cols):
        x[:, c] = sum(ys[c][i] * Z[i][:, c] for i in range(len(ys[c])))
    return x, j + 1


class _ContactSystem:
    """The steady contact with a given active set A (face nodes in contact): K_ve x = S_A^T f_A,
    u_y(A) - d = z_A, sum f_A = F, solved by GMRES preconditioned with the same system on the
    local stiffness (``_SteadyOperator.lu``), whose contact part is the dense compliance of the
    active face nodes under that stiffness (one LU solve per node, when a node first joins)."""

    def __init__(self, op: "_SteadyOperator", contact: np.ndarray):
        self.op, self.contact = op, contact
        self.Z: dict[int, np.ndarray] = {}            # face node -> K_loc^-1 S^T e_j

    def prepare(self, nodes) -> None:
        """The compliance columns of the face ``nodes`` not yet known, in one multi-column LU solve
        (SuperLU's triangular sweeps cost less per column with many right-hand sides)."""
        missing = [int(j) for j in nodes if int(j) not in self.Z]
        if not missing:
            return
        units = np.zeros((self.op.n, len(missing)))
        units[self.contact[missing], np.arange(len(missing))] = 1.0
        solved = self.op.lu.solve(units)
        for k, j in enumerate(missing):
            self.Z[j] = np.ascontiguousarray(solved[:, k])

    def column(self, j: int) -> np.ndarray:
        if j not in self.Z:
            unit = np.zeros(self.op.n)
            unit[self.contact[j]] = 1.0
            self.Z[j] = self.op.lu.solve(unit)
        return self.Z[j]

    def solve(self, active: np.ndarray, z_face: np.ndarray, total: float, start: np.ndarray | None, tol: float):
        """(x, f on the active nodes, d, GMRES iterations); ``start``: a first guess of (x, f, d)."""
        from scipy.linalg import lu_factor, lu_solve

        op, n = self.op, self.op.n
        dofs = self.contact[active]
        k = active.size
        self.prepare(active)
        Zl = np.stack([self.column(j) for j in active], axis=1)       # (n, k)
        small = np.zeros((k + 1, k + 1))
        small[:k, :k] = Zl[dofs]
        small[:k, k] = -1.0
        small[k, :k] = 1.0
        factors = lu_factor(small)
        c = 1.0 / float(np.mean(np.diag(small)[:k]))    # the gap rows in force units: c ~ stiffness

        def apply(Y):
            x, f, d = Y[:n], Y[n:n + k], Y[n + k:]
            r1 = op.apply(x)
            r1[dofs] -= f
            return np.concatenate([r1, c * (x[dofs] - d), f.sum(axis=0, keepdims=True)])

        def precondition(R):
            r1, r2, r3 = R[:n], R[n:n + k] / c, R[n + k:]
            x0 = op.lu.solve(r1[:, 0])[:, None] if R.shape[1] == 1 else op.lu.solve(r1)
            fd = lu_solve(factors, np.concatenate([r2 - x0[dofs], r3]))
            return np.concatenate([x0 + Zl @ fd[:k], fd])

        rhs = np.concatenate([np.zeros(n), c * z_face[active], [total]])[:, None]
        if start is None:
            y0, residual = np.zeros_like(rhs), rhs
        else:
            y0 = start[:, None]
            residual = rhs - apply(y0)
        # the tolerance is on the residual relative to the right-hand side, not to the correction
        relative = tol * float(np.linalg.norm(rhs)) / max(float(np.linalg.norm(residual)), 1e-300)
        if relative >= 1.0:
            return y0[:n, 0], y0[n:n + k, 0], float(y0[n + k, 0]), 0
        dy, its = _block_gmres(apply, precondition, residual, relative, 300)
        y = (y0 + dy)[:, 0]
        return y[:n], y[n:n + k], float(y[n + k]), its


def solve_fe_steady(profile, block, pressure_Pa: float, speed_m_s: float,
                    resolution: SteadyResolution = SteadyResolution(), estimate=None, tol: float = 1e-9) -> FESliding:
    """The steady sliding state at one speed on a periodic block (see the module docstring).
    ``estimate``: (intervals to grade towards, narrowest contact width, loaded intervals at the
    speed) from ``contact_intervals`` (computed when not given). ``tol``: GMRES relative residual.
    The contact: a primal-dual active set iteration (semi-smooth Newton on min(f, c gap)) from
    the estimate's loaded nodes, each set solved by ``_ContactSystem`` from the last solution."""
    t0 = time.perf_counter()
    if block.height_m is None:
        raise ValueError("the FE method needs a finite block height")
    if getattr(block, "bulk", "elastic") != "elastic":
        raise ValueError("the FE method models an elastic bulk modulus (bulk='elastic')")
    if not pressure_Pa > 0.0 or not speed_m_s > 0.0:
        raise ValueError(f"the steady FE needs a positive pressure and speed, got {pressure_Pa} Pa, {speed_m_s} m/s")
    G0, g, tau, g_inf = prony_for_time_domain(block.material)
    period, height = float(profile.period_m), float(block.height_m)
    intervals, narrowest, loaded = estimate if estimate is not None else contact_intervals(
        profile, block, pressure_Pa, speed_m_s)[:3]
    h = narrowest / resolution.per_contact
    fitted = None
    if len(loaded) == 1 and loaded[0][1] - loaded[0][0] < 0.5 * period:
        fitted = (loaded[0][0], loaded[0][1], resolution.per_contact)    # one contact: its edges on nodes
    m = build_steady_mesh(period, height, intervals, h, resolution.growth, max(h, period / resolution.max_fraction),
                          centre=_tip(profile, intervals, period) if len(intervals) == 1 else None, fitted=fitted)
    op = _SteadyOperator(m, G0, g, tau, g_inf, block.bulk_modulus, speed_m_s)
    normal_force = pressure_Pa * period
    z_face = profile.height(m.contact_x)
    system = _ContactSystem(op, m.contact)
    active = _start_set(m.contact_x, loaded, period)
    scale = float(np.ptp(z_face)) or 1.0
    system.prepare(active)
    c = 1.0 / float(np.mean([system.column(j)[m.contact[j]] for j in active]))   # force per gap
    start, seen, iterations = None, set(), 0
    for _ in range(60):
        x, f_active, d, its = system.solve(active, z_face, normal_force, start, tol)
        iterations += its
        f = np.zeros(m.contact.size)
        f[active] = f_active
        gap = x[m.contact] - z_face - d
        gap[active] = 0.0
        new = np.nonzero((f - c * gap) > 0.0)[0]
        if np.array_equal(new, active) and (gap >= -1e-9 * scale).all():
            break
        if new.size == 0 or new.tobytes() in seen:
            raise RuntimeError("the steady FE contact (active set) cycles")
        seen.add(new.tobytes())
        active = new
        start = np.concatenate([x, np.maximum(f[active], 0.0), [d]])
    else:
        raise RuntimeError("the steady FE contact (active set) did not settle in 60 iterations")
    q = op.arms(x[:m.n_u, None])[..., 0]
    state = _state(profile, m, q, f, x[m.contact], d, G0, g, tau, speed_m_s, normal_force,
                   op.n + 3 * g.size * m.weights.size, resolution, t0)
    state.solver_iterations = iterations
    state.mesh_summary = {"columns": m.columns, "rows": m.rows, "smallest_element_m": m.smallest_m,
                          "elements": m.n_elements}
    return state


def _tip(profile, intervals, period: float) -> float:
    """The highest point of the profile inside the (one) interval, refined by a parabola."""
    a, b = intervals[0]
    x = np.linspace(a, b, 4097)
    z = profile.height(x)
    i = min(max(int(np.argmax(z)), 1), x.size - 2)
    curvature = z[i - 1] - 2.0 * z[i] + z[i + 1]
    dx = x[1] - x[0]
    shift = 0.5 * (z[i - 1] - z[i + 1]) / curvature * dx if curvature < 0.0 else 0.0
    return float(x[i] + shift)


def _start_set(x: np.ndarray, intervals, period: float) -> np.ndarray:
    """The face nodes inside the loaded intervals of the estimate (the first active set)."""
    inside = np.zeros(x.size, dtype=bool)
    for a, b in intervals:
        for shift in (-period, 0.0, period):
            inside |= (x >= a + shift) & (x <= b + shift)
    if not inside.any():
        inside[int(np.argmin(np.abs(x - 0.5 * (intervals[0][0] + intervals[0][1]))))] = True
    return np.nonzero(inside)[0]


def _state(profile, m: SteadyMesh, arms, f, uc, d, G0, g, tau, speed, normal_force, n_total, resolution, t0):
    period = m.length_m
    mu = float(f @ profile.slope(m.contact_x)) / normal_force
    n_q = m.weights.size
    density = np.zeros(n_q)
    for i in range(g.size):
        q = arms[i]
        dev2 = q[0] ** 2 + q[1] ** 2 + 2.0 * q[2] ** 2 - (q[0] + q[1]) ** 2 / 3.0
        G_i = G0 * g[i]
        density += 2.0 * G_i * dev2 / tau[i]          # h : h / (2 eta), h = 2 G_i dev q, eta = G_i tau
    mu_energy = float(density @ m.weights) / (normal_force * speed)
    top = float(profile.top_m)
    surface = uc - d
    below = top - surface
    w = m.contact_w
    pressure = f / w
    z_face = profile.height(m.contact_x)
    fraction = float(w[f > 0.0].sum()) / period
    indentation = top - float(w @ surface) / period
    profile_rows = dissipation_by_depth(m, density)
    return FESliding(
        speed_m_s=float(speed), mu=mu, mu_energy=mu_energy, mu_work=mu, mu_per_period=[mu],
        mu_energy_per_period=[mu_energy], contact_fraction=fraction, indentation_mean_m=indentation,
        approach_m=float(d), periods=0, steady=True, steady_change=0.0, dissipation_split=None,
        x_m=m.contact_x.copy(), z_m=z_face, pressure_Pa=pressure, surface_m=surface,
        indentation_amplitude_m=0.5 * float(below.max() - below.min()), indentation_max_m=float(below.max()),
        indentation_cavity_m=float(below[int(np.argmin(z_face))]), n_dofs=int(n_total), steps=0,
        wall_time_s=time.perf_counter() - t0, resolution=resolution, dissipation_profile=profile_rows)
