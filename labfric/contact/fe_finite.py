"""Finite-strain time-domain FE solver of viscoelastic hysteresis friction (issue 6, method 2, large strain).

The same problem as ``labfric.contact.fe`` (read its docstring first: block of height H bonded to a
rigid back at y = H, periodic in x or of finite length with free ends, pressed with the nominal
pressure p0 onto the rigid substrate z(x), relaxed, then slid at speed v; frictionless; the rubber's
frame, the substrate under the material point at current x being z(x + v t)), but at finite strain
with a Yeoh hyperelastic relaxed response. The linear solver is the small-strain limit of this one
(tests/test_contact_fe_finite.py checks that limit to 1 %).

Kinematics and the mixed formulation
------------------------------------
Total Lagrangian, plane strain: F = I + Grad u (2 x 2, F33 = 1), C = F^T F, J = det F,
I1 = tr C + 1, I1b = J^(-2/3) I1. Mixed u-p Taylor-Hood P2/P1 triangles (the mesh of contact_fe,
inf-sup stable, no locking up to exact incompressibility), the perturbed-Lagrangian energy
    Pi(u, p) = int [ W_iso(C) + p (J - 1) - p^2 / (2 K) ] dV - (work of the contact forces),
K the bulk modulus of the block (K = inf for nu = 1/2: J = 1 weakly; then p is the Lagrange
multiplier of incompressibility; p is the mean Cauchy stress, tension positive). The first
Piola stress is P = F S_iso + p cof F (in 2-D J F^-T = cof F is linear in F, so the volumetric
tangent is p times a constant tensor); the residuals are int P : Grad w and int q (J - 1 - p/K).

Material (relaxed Yeoh + Prony series on the instantaneous isochoric stress)
---------------------------------------------------------------------------
The Yeoh energy W(I1b) = C10 (I1b-3) + C20 (I1b-3)^2 + C30 (I1b-3)^3 is the RELAXED (long-term)
response, so the instantaneous energy is W0 = W / g_inf (thesis Table 10 with Table 18: G0 = 2 C10
/ g_inf). Its isochoric PK2 stress and tangent (derived by hand, checked by finite differences in
the tests):  N = dI1b/dC = J^(-2/3) (I - I1/3 C^-1),  S_W = 2 W'(I1b) N,
    dS_W/dE = 4 [ W'' N (x) N + W' J^(-2/3) ( -1/3 (I (x) C^-1 + C^-1 (x) I) + I1/9 C^-1 (x) C^-1
                                              + I1/3 C^-1 (.) C^-1 ) ],
with (A (.) B)_IJKL = (A_IK B_JL + A_IL B_JK)/2, all tensors 3-D restricted to the in-plane
components (C33 = 1 is fixed, so the out-of-plane components never enter the virtual work).

Viscoelasticity: the variant implemented is the hereditary integral on the isochoric PK2 stress
of W0 (Simo 1987 in the form of Holzapfel, Nonlinear Solid Mechanics (2000) sec. 6.10, and
ABAQUS' finite-strain Prony option), S_iso(t) = g_inf S0(t) + sum_i Q_i(t),
Q_i(t) = int_0^t g_i exp(-(t-s)/tau_i) dS0/ds ds, S0 = S_W / g_inf, integrated by the recursive
update that is exact for S0 linear in time over a step:
    Q_i(n+1) = e_i Q_i(n) + g_i beta_i (S0(n+1) - S0(n)),  e_i = exp(-dt/tau_i),
    beta_i = (1 - e_i)/(dt/tau_i).
So S_iso(n+1) = (gamma / g_inf) S_W(C(n+1)) + H_n with gamma = g_inf + sum g_i beta_i and the
history H_n = sum_i (e_i Q_i(n) - g_i beta_i S0(n)) fixed during the step: the algorithmic tangent
is gamma/g_inf times the Yeoh tangent plus the geometric term of S_iso (H included). At small
strain S0 -> 2 G0 dev eps and Q_i -> h_i: this is exactly contact_fe's update (thesis Eq. 84).
The Q_i are not re-projected onto the current deviatoric space (Holzapfel's form, not Simo's
DEV of the fictitious stress); at small strain both coincide.

Dissipation. Write Q_i = g_i (S0(E) - A_i) with the internal stress-like variable A_i, dA_i/dt =
(S0 - A_i)/tau_i (this is the evolution equation). With the viscous strain E_v,i defined by
S0(E_v,i) = A_i, the arm free energy Psi_i = g_i [W0(E) - W0(E_v) - S0(E_v) : (E - E_v)] (the
Bregman divergence of the convex W0) gives dPsi_i/dE = Q_i, and the dissipation rate
D_i = -dPsi_i/dE_v : dE_v/dt = (g_i/tau_i) (S0(E) - S0(E_v)) : (E - E_v) >= 0 where W0 is convex
(assumed: the Yeoh energy is convex in E near the reference state, and E_v with S0(E_v) = A_i is
assumed to exist; the cycle identity below, which is what is computed, needs neither); at small
strain D_i = h_i : h_i / (2 G0 g_i tau_i) = h:h/(2 eta_i), contact_fe's density. Over a steady
period every state function (Psi_i, W, the volumetric energy) returns to its value at each
material point, so the energy dissipated at a point over the period equals the work done on the
arms, sum_i oint Q_i : dE: that is what is integrated (no inversion S0(E_v) = A_i needed), with
the step mean of Q_i that the update assumes (Q_bar = beta_i Q_i(n) + g_i a2_i dS0, a2 = (1 -
beta)/(dt/tau)) times dE. mu_energy is its sum over the block and the last period divided by
F_N * lambda (thesis Eq. 107); the dissipation profile and the finite block's split use the same
per-point period integral (it is a true dissipation density only over a whole steady period).

Contact
-------
Node-to-surface, frictionless, at every node of the contact face (P2 vertices and midsides) against
the moving rigid profile: the current position of node j is (X_j + u_x, u_y), the substrate is
y = z(xi) + d, xi = X_j + u_x + v t, d the approach (unknown: load control, sum of the vertical
contact forces = F_N = p0 L per unit depth, L the undeformed length). The constraint is written
with the vertical gap phi_j = u_y - z(xi_j) - d >= 0; the gap along the substrate normal is
phi / sqrt(1 + z'^2), so both have the same sign and zero set, and the constraint force
lambda_j grad phi_j = lambda_j (-z'(xi), 1) is along the substrate normal (frictionless);
lambda_j >= 0 is its vertical component. The tangential force on the substrate is sum lambda_j
z'(xi_j) (its substrate-parallel resultant projected on x; with the normal loads sum lambda_j =
F_N), mu = its period mean / F_N, as in contact.fe. Solution: semi-smooth Newton on the
Lagrangian Pi - F_N d - lambda . phi (primal-dual active set A = {lambda_j - c phi_j > 0}, c = the
algorithmic shear modulus); per iteration one sparse LU (SuperLU, minimum degree on A^T + A in
symmetric mode, partial pivoting as the fallback) of the symmetric saddle-point matrix
    [[K_T + H_c, -G_A^T, 0], [-G_A, 0, 1], [0, 1^T, 0]]
for (du, dp; dlambda_A; dd): K_T the consistent tangent (element matrices vectorised over the
quadrature points and scattered into a CSR pattern built once), G_A the rows grad phi_j =
(-z', 1) of the active nodes, H_c the curvature term of -lambda . phi restricted to the substrate's
tangent plane, lambda z''/(1 + z'^2) t t with t = (1, z')/sqrt(1 + z'^2) (the exact Hessian
lambda z'' e_x e_x has the same reduced Hessian, but its normal part makes the matrix nearly
singular on the steep, strongly curved flanks of the multi-indenter; z'' by central differences of
the profile's slope). Globalisation and cost: a step that would move a contact node by more than
a quarter of the node spacing is shortened (an active-set change far from the solution must
not let the contact patch run off a tip); the factorisation is reused (chord steps, also across
time steps) while the active set is unchanged and the residual falls by at least 2 per
iteration. A node that switches in and out of contact three times (in contact only with a tensile
force, penetrating when released: a quadratic face edge partly in contact needs a negative force
at its far vertex, and the active-set method converges only for M-matrix-like compliances) is
held in contact; the tensile share of the load that this admits is recorded
(``contact_tensile_max`` on the result) and a step fails above 10 %. Converged when the active set
repeats, the step is undamped and below 1e-8 of the displacements and the out-of-balance force
below 1e-6 F_N. The static start is load-stepped (adaptive increments) from the first touch of
the highest tip. Meshes that resolve the contact by fewer than about 3 elements (the
multi-indenter at 0.26 MPa below 32 elements per period) do not converge: the solver raises
RuntimeError rather than returning an unconverged state.

Time stepping, steady state and outputs: as contact_fe (steps per period lambda / v, periods until
mu and the dissipation change by less than steady_tol, Aitken limits, the removal of the arms'
period means after each period - still a fixed point of the steady state, since Q_i is a
convolution of the periodic dS0/dt whose mean is zero). Results in contact_fe's ``FESliding``:
x_m are the nodes' current x positions at the last step, pressure_Pa the vertical nodal force per
undeformed tributary length, the contact fraction the deformed (current x) contact length over
L (the run ends placed by the square-root edge law between the last loaded and the first free
constraint, with the current spacings), the indentation the mean over the current x of the depth of the deformed surface
below the tip plane (3-point Gauss on each quadratic face edge), the dissipation rows by undeformed
depth. ``solve_fe_finite_static`` is the load-only relaxed indentation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy import sparse

from labfric.contact.fe_common import (FEResolution, FESliding, PeriodRecord, _coarsening_mesh, contact_face,
                                       dissipation_by_depth, prony_for_time_domain, reduce_dofs, taylor_hood_bases)

__all__ = ["Yeoh", "yeoh_plane_strain", "FiniteMesh", "build_finite_mesh", "ProblemState", "SimoArms",
           "solve_fe_finite_sliding", "solve_fe_finite_static", "pure_shear_nominal_stress",
           "arm_mean_coefficients", "solve_prescribed", "assemble", "deformation_gradient", "green_lagrange"]


# ---------------------------------------------------------------------------------------------
# material
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Yeoh:
    """W = C10 (I1b-3) + C20 (I1b-3)^2 + C30 (I1b-3)^3 (Pa): the relaxed isochoric energy."""

    C10: float
    C20: float = 0.0
    C30: float = 0.0

    @classmethod
    def from_table10(cls, compound: str) -> "Yeoh":
        from labfric.data import read_table

        t = read_table("yeoh_table10.csv")
        row = t.loc[t["compound"] == compound]
        if row.empty:
            raise ValueError(f"no Yeoh parameters for {compound!r} in Table 10")
        r = row.iloc[0]
        return cls(float(r["C10_MPa"]) * 1e6, float(r["C20_MPa"]) * 1e6, float(r["C30_MPa"]) * 1e6)

    @classmethod
    def neo_hooke(cls, shear_modulus_Pa: float) -> "Yeoh":
        return cls(0.5 * float(shear_modulus_Pa))

    @property
    def shear_modulus(self) -> float:
        return 2.0 * self.C10

    def dW(self, I1b):
        x = np.asarray(I1b) - 3.0
        return self.C10 + 2.0 * self.C20 * x + 3.0 * self.C30 * x * x

    def d2W(self, I1b):
        x = np.asarray(I1b) - 3.0
        return 2.0 * self.C20 + 6.0 * self.C30 * x


def pure_shear_nominal_stress(yeoh: Yeoh, stretch):
    """Incompressible pure shear (plane strain, stretches l, 1, 1/l): P = 2 (l - l^-3) dW/dI1 with
    I1 = l^2 + 1 + l^-2 (physics.md section 3, thesis Table 3). Pa."""
    l = np.asarray(stretch, dtype=float)
    return 2.0 * (l - l ** -3) * yeoh.dW(l * l + 1.0 + l ** -2)


_EYE2 = np.eye(2)


def yeoh_plane_strain(F: np.ndarray, yeoh: Yeoh, tangent: bool = True):
    """Isochoric PK2 stress S (..., 2, 2) (Pa) of the Yeoh energy at the plane-strain deformation
    gradients F (..., 2, 2), and its tangent dS/dE (..., 2, 2, 2, 2) (see the module docstring);
    also returns J = det F."""
    C = np.einsum("...ki,...kj->...ij", F, F)
    detC = C[..., 0, 0] * C[..., 1, 1] - C[..., 0, 1] * C[..., 1, 0]
    Ci = np.empty_like(C)
    Ci[..., 0, 0] = C[..., 1, 1] / detC
    Ci[..., 1, 1] = C[..., 0, 0] / detC
    Ci[..., 0, 1] = -C[..., 0, 1] / detC
    Ci[..., 1, 0] = -C[..., 1, 0] / detC
    I1 = C[..., 0, 0] + C[..., 1, 1] + 1.0
    j23 = detC ** (-1.0 / 3.0)
    I1b = j23 * I1
    W1 = yeoh.dW(I1b)
    N = j23[..., None, None] * (_EYE2 - (I1 / 3.0)[..., None, None] * Ci)
    S = 2.0 * W1[..., None, None] * N
    J = F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0]
    if not tangent:
        return S, None, J
    W2 = yeoh.d2W(I1b)
    I = _EYE2
    IxCi = np.einsum("ij,...kl->...ijkl", I, Ci)
    CixI = np.einsum("...ij,kl->...ijkl", Ci, I)
    CixCi = np.einsum("...ij,...kl->...ijkl", Ci, Ci)
    CidCi = 0.5 * (np.einsum("...ik,...jl->...ijkl", Ci, Ci) + np.einsum("...il,...jk->...ijkl", Ci, Ci))
    dN = j23[..., None, None, None, None] * (-(IxCi + CixI) / 3.0 + (I1 / 9.0)[..., None, None, None, None] * CixCi
                                              + (I1 / 3.0)[..., None, None, None, None] * CidCi)
    CC = 4.0 * (W2[..., None, None, None, None] * np.einsum("...ij,...kl->...ijkl", N, N)
                + W1[..., None, None, None, None] * dN)
    return S, CC, J


# d(cof F)_iJ / dF_kL in 2-D: cof F = [[F22, -F21], [-F12, F11]]
_DCOF = np.zeros((2, 2, 2, 2))
_DCOF[0, 0, 1, 1] = 1.0
_DCOF[1, 1, 0, 0] = 1.0
_DCOF[0, 1, 1, 0] = -1.0
_DCOF[1, 0, 0, 1] = -1.0


def _cofactor(F):
    cof = np.empty_like(F)
    cof[..., 0, 0] = F[..., 1, 1]
    cof[..., 1, 1] = F[..., 0, 0]
    cof[..., 0, 1] = -F[..., 1, 0]
    cof[..., 1, 0] = -F[..., 0, 1]
    return cof


def arm_mean_coefficients(dt: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e, beta, a2) per arm: e = exp(-x), beta = (1 - e)/x, a2 = (1 - beta)/x, x = dt/tau. Over a
    step in which S0 grows linearly, Q(t) = e^(-t/tau) Q_n + g tau (1 - e^(-t/tau)) dS0/dt, whose
    step mean is beta Q_n + g a2 dS0 (series for small x where the closed forms cancel)."""
    x = dt / np.asarray(tau, dtype=float)
    small = x < 1e-4
    xs = np.where(small, 1.0, x)
    e = np.exp(-x)
    beta = np.where(small, 1.0 - x / 2.0 + x * x / 6.0, -np.expm1(-xs) / xs)
    a2 = np.where(small, 0.5 - x / 6.0 + x * x / 24.0, (1.0 - beta) / xs)
    return e, beta, a2


# ---------------------------------------------------------------------------------------------
# mesh: element-level operators for the nonlinear assembly
# ---------------------------------------------------------------------------------------------

@dataclass
class FiniteMesh:
    """Element-level data of the P2/P1 block for the nonlinear assembly (reduced unknowns: free
    displacement dofs, then pressure dofs, as in contact.fe.BlockMesh)."""

    length_m: float
    height_m: float
    periodic: bool
    n_u: int
    n_p: int
    u_reduce: np.ndarray        # full u dof -> reduced index (-1 prescribed)
    edofs_u: np.ndarray         # (n_el, 12) full u dofs of each element
    edofs_p: np.ndarray         # (n_el, 3) reduced p dofs
    B: np.ndarray               # (n_el, n_qp, 12, 4): d(w_i)/dX_J of each local dof, column 2 i + J
    psi: np.ndarray             # (n_el, n_qp, 3) pressure basis
    w: np.ndarray               # (n_el, n_qp) quadrature weights
    comp_local: np.ndarray      # (12,) component of each local u dof
    grad_local: np.ndarray      # (n_el, n_qp, 12, 2)
    doflocs: np.ndarray         # (2, n_full) undeformed positions of the full u dofs
    dof_comp: np.ndarray        # (n_full,)
    # CSR pattern of the (n_u + n_p) square matrix
    scatter: np.ndarray         # positions in the CSR data of the valid local entries
    valid: np.ndarray           # flat indices of the valid local entries (of n_el * 15 * 15)
    indices: np.ndarray
    indptr: np.ndarray
    rvalid: np.ndarray          # flat indices of the valid local residual entries (of n_el * 15)
    rindex: np.ndarray          # their reduced indices
    # contact face, sorted by X (periodic: x = L tied to x = 0 and left out)
    contact_ux: np.ndarray      # reduced u_x index of each contact node
    contact_uy: np.ndarray      # reduced u_y index
    contact_x: np.ndarray       # undeformed X (m)
    contact_w: np.ndarray       # undeformed tributary lengths (m)
    # per quadrature point (flattened, element-major) for the outputs
    weights: np.ndarray
    centroid_x: np.ndarray
    centroid_y: np.ndarray
    row_edges_y: np.ndarray
    n_elements: int = 0

    @property
    def n_dofs(self) -> int:
        return self.n_u + self.n_p

    @property
    def n_q(self) -> int:
        return self.w.size


def build_finite_mesh(length: float, height: float, elements_x: int, periodic: bool, growth: float = 1.25,
                      first_aspect: float = 1.0, coarsen: float = 1.5, min_columns: int = 4,
                      fixed: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None = None) -> FiniteMesh:
    """The mesh of ``contact.fe.build_block_mesh`` (same rows, columns and P2/P1 elements, 3-point
    quadrature) with element-level operators. ``fixed(x, y, component) -> bool mask`` selects the
    prescribed displacement dofs (default: the bonded top y = height); their values are given to
    the solver (zero for the block)."""
    mesh = _coarsening_mesh(length, height, elements_x, growth, first_aspect, coarsen, min_columns)
    ub, pb, comp = taylor_hood_bases(mesh)
    n_el = mesh.t.shape[1]
    n_qp = ub.dx.shape[1]
    partner = np.empty(ub.N, dtype=int)   # the other component's dof at the same node
    partner[ub.nodal_dofs[0]] = ub.nodal_dofs[1]
    partner[ub.nodal_dofs[1]] = ub.nodal_dofs[0]
    partner[ub.facet_dofs[0]] = ub.facet_dofs[1]
    partner[ub.facet_dofs[1]] = ub.facet_dofs[0]
    locs = ub.doflocs
    tol = 1e-9 * max(length, height)
    fixed_mask = (np.abs(locs[1] - height) < tol) if fixed is None else np.asarray(fixed(locs[0], locs[1], comp),
                                                                                   dtype=bool)
    u_reduce, n_u = reduce_dofs(locs, fixed_mask, comp, length, tol, periodic)
    p_reduce, n_p = reduce_dofs(pb.doflocs, None, np.zeros(pb.N, dtype=int), length, tol, periodic)

    edofs_u = ub.element_dofs.T.copy()                      # (n_el, 12)
    comp_local = comp[edofs_u[0]]
    grad = np.stack([ub.basis[j][0].grad[comp_local[j]] for j in range(12)], axis=0)  # (12, 2, n_el, n_qp)
    grad = np.transpose(grad, (2, 3, 0, 1)).copy()         # (n_el, n_qp, 12, 2)
    B = np.zeros((n_el, n_qp, 12, 4))
    for a in range(12):
        B[:, :, a, 2 * comp_local[a]:2 * comp_local[a] + 2] = grad[:, :, a, :]
    psi = np.stack([np.asarray(pb.basis[j][0]) for j in range(3)], axis=-1)  # (n_el, n_qp, 3)
    edofs_p = p_reduce[pb.element_dofs.T]
    w = np.asarray(ub.dx).copy()

    # CSR pattern
    glob = np.concatenate([u_reduce[edofs_u], n_u + edofs_p], axis=1)  # (n_el, 15)
    ok = glob >= 0
    rows = np.broadcast_to(glob[:, :, None], (n_el, 15, 15))
    cols = np.broadcast_to(glob[:, None, :], (n_el, 15, 15))
    okm = (ok[:, :, None] & ok[:, None, :]).ravel()
    valid = np.nonzero(okm)[0]
    n = n_u + n_p
    key = rows.ravel()[valid].astype(np.int64) * n + cols.ravel()[valid]
    unique, scatter = np.unique(key, return_inverse=True)
    indices = (unique % n).astype(np.int32)
    indptr = np.searchsorted(unique // n, np.arange(n + 1)).astype(np.int32)
    rvalid = np.nonzero(ok.ravel())[0]
    rindex = glob.ravel()[rvalid]

    # contact face (the same as contact_fe's), and the x unknown beside each of its u_y unknowns
    contact_uy, contact_x, contact_w, dofs_y = contact_face(mesh, locs, comp, tol, u_reduce, n_u)
    rx = np.full(n_u, -1)
    rx[u_reduce[dofs_y]] = u_reduce[partner[dofs_y]]
    centroid_x = np.repeat(mesh.p[0, mesh.t].mean(axis=0), n_qp)
    centroid_y = np.repeat(mesh.p[1, mesh.t].mean(axis=0), n_qp)
    return FiniteMesh(length, height, periodic, n_u, n_p, u_reduce, edofs_u, edofs_p, B, psi, w, comp_local, grad,
                      locs, comp, scatter, valid, indices, indptr, rvalid, rindex,
                      rx[contact_uy], contact_uy, contact_x, contact_w,
                      w.ravel().copy(), centroid_x, centroid_y, np.unique(mesh.p[1]), n_el)


# ---------------------------------------------------------------------------------------------
# the nonlinear assembly
# ---------------------------------------------------------------------------------------------

@dataclass
class ProblemState:
    """What the assembly needs besides the unknowns: the material, the bulk modulus, the factor
    gamma/g_inf on the Yeoh stress and the history PK2 stress H (n_q, 2, 2) of the step, and the
    prescribed values of the full displacement dofs."""

    yeoh: Yeoh
    bulk: float
    factor: float = 1.0
    history: np.ndarray | None = None
    prescribed: np.ndarray | None = None


def _full_displacement(m: FiniteMesh, U: np.ndarray, prescribed: np.ndarray | None) -> np.ndarray:
    u = np.zeros(m.u_reduce.size) if prescribed is None else np.array(prescribed, dtype=float)
    free = m.u_reduce >= 0
    u[free] = U[m.u_reduce[free]]
    return u


def deformation_gradient(m: FiniteMesh, U: np.ndarray, prescribed: np.ndarray | None = None) -> np.ndarray:
    """F at the quadrature points, (n_el, n_qp, 2, 2)."""
    ue = _full_displacement(m, U, prescribed)[m.edofs_u]          # (n_el, 12)
    Fu = np.matmul(ue[:, None, None, :], m.B)[:, :, 0, :]          # (n_el, n_qp, 4): du_i/dX_J at 2i+J
    return Fu.reshape(Fu.shape[:2] + (2, 2)) + _EYE2


def assemble(m: FiniteMesh, U: np.ndarray, st: ProblemState, matrix: bool = True):
    """(residual (n_dofs,), tangent CSR or None, F, S_W (n_el, n_qp, 2, 2)) at the reduced unknowns
    U: residual = [int P : Grad w ; int q (J - 1 - p/K)] (internal forces, no contact)."""
    F = deformation_gradient(m, U, st.prescribed)
    p = np.einsum("eqb,eb->eq", m.psi, U[m.n_u + m.edofs_p])
    S_W, CC, J = yeoh_plane_strain(F, st.yeoh, tangent=matrix)
    S = st.factor * S_W
    if st.history is not None:
        S = S + st.history.reshape(S.shape)
    cof = _cofactor(F)
    P = np.einsum("eqiM,eqMJ->eqiJ", F, S) + p[..., None, None] * cof
    wP = (m.w[..., None] * P.reshape(P.shape[:2] + (4,)))
    Ru = np.matmul(m.B, wP[..., None])[..., 0].sum(axis=1)
    inv_bulk = 0.0 if math.isinf(st.bulk) else 1.0 / st.bulk
    Rp = np.einsum("eqb,eq->eb", m.psi, m.w * (J - 1.0 - p * inv_bulk))
    R = np.bincount(m.rindex, weights=np.concatenate([Ru, Rp], axis=1).ravel()[m.rvalid], minlength=m.n_dofs)
    if not matrix:
        return R, None, F, S_W
    A = (np.einsum("ik,eqJL->eqiJkL", _EYE2, S)
         + st.factor * np.einsum("eqiJNL,eqkN->eqiJkL", np.einsum("eqiM,eqMJNL->eqiJNL", F, CC), F)
         + p[..., None, None, None, None] * _DCOF)
    A = A.reshape(A.shape[:2] + (4, 4)) * m.w[..., None, None]
    Kuu = np.matmul(np.matmul(m.B, A), np.swapaxes(m.B, -1, -2)).sum(axis=1)
    cw = cof.reshape(cof.shape[:2] + (4,)) * m.w[..., None]
    Bc = np.matmul(m.B, cw[..., None])[..., 0]                            # (n_el, n_qp, 12)
    Kup = np.matmul(np.swapaxes(Bc, 1, 2), m.psi)                          # (n_el, 12, 3)
    Kpp = -inv_bulk * np.matmul(np.swapaxes(m.psi * m.w[..., None], 1, 2), m.psi)
    n_el = Kuu.shape[0]
    Ke = np.zeros((n_el, 15, 15))
    Ke[:, :12, :12] = Kuu
    Ke[:, :12, 12:] = Kup
    Ke[:, 12:, :12] = np.transpose(Kup, (0, 2, 1))
    Ke[:, 12:, 12:] = Kpp
    data = np.bincount(m.scatter, weights=Ke.ravel()[m.valid], minlength=m.indices.size)
    K = sparse.csr_matrix((data, m.indices, m.indptr), shape=(m.n_dofs, m.n_dofs))
    return R, K, F, S_W


def green_lagrange(F: np.ndarray) -> np.ndarray:
    """E = (F^T F - I)/2 as (..., 3) components (11, 22, 12)."""
    C = np.einsum("...ki,...kj->...ij", F, F)
    return 0.5 * np.stack([C[..., 0, 0] - 1.0, C[..., 1, 1] - 1.0, C[..., 0, 1]], axis=-1)


def _voigt(S: np.ndarray) -> np.ndarray:
    """(..., 2, 2) symmetric -> (..., 3) components (11, 22, 12)."""
    return np.stack([S[..., 0, 0], S[..., 1, 1], S[..., 0, 1]], axis=-1)


def _tensor(v: np.ndarray) -> np.ndarray:
    out = np.empty(v.shape[:-1] + (2, 2))
    out[..., 0, 0] = v[..., 0]
    out[..., 1, 1] = v[..., 1]
    out[..., 0, 1] = out[..., 1, 0] = v[..., 2]
    return out


class SimoArms:
    """The Prony internal variables Q_i (n_arms, n_q, 3) (PK2, components 11, 22, 12) of the
    finite-strain model and their recursive update for a fixed step dt (module docstring).
    ``g``: the Prony weights g_i, ``g_inf``; S0 = S_W / g_inf is tracked from ``start`` (the
    Yeoh stress of the start state, (n_q, 3))."""

    def __init__(self, g: np.ndarray, tau: np.ndarray, g_inf: float, dt: float, S_W_start: np.ndarray):
        self.g = np.asarray(g, dtype=float)
        self.tau = np.asarray(tau, dtype=float)
        self.g_inf = float(g_inf)
        self.set_step(dt)
        self.S0 = np.array(S_W_start, dtype=float) / self.g_inf
        self.Q = np.zeros((self.g.size,) + self.S0.shape)

    def set_step(self, dt: float) -> None:
        """The coefficients of a step dt (the algorithmic factor gamma / g_inf included)."""
        self.dt = float(dt)
        self.e, self.beta, self.a2 = arm_mean_coefficients(dt, self.tau)
        self.factor = (self.g_inf + float(np.sum(self.g * self.beta))) / self.g_inf

    def history(self) -> np.ndarray:
        """H_n = sum_i (e_i Q_i - g_i beta_i S0(n)) as (n_q, 2, 2)."""
        H = np.tensordot(self.e, self.Q, axes=1) - float(np.sum(self.g * self.beta)) * self.S0
        return _tensor(H)

    def advance(self, S_W_new: np.ndarray, dE: np.ndarray) -> np.ndarray:
        """Update to the new Yeoh stress (n_q, 3); returns the work done on all arms over the step
        per unit undeformed volume (n_q,), with the step mean of Q_i under the update's assumption."""
        dS0 = S_W_new / self.g_inf - self.S0
        shear = np.array([1.0, 1.0, 2.0])
        dEw = dE * shear
        work = (np.tensordot(self.beta, self.Q, axes=1) * dEw).sum(axis=-1) \
            + float(np.sum(self.g * self.a2)) * (dS0 * dEw).sum(axis=-1)
        self.Q *= self.e[:, None, None]
        self.Q += (self.g * self.beta)[:, None, None] * dS0[None]
        self.S0 += dS0
        return work

    def total_stress(self, S_W: np.ndarray) -> np.ndarray:
        """g_inf S0 + sum Q_i = S_W + sum Q_i at the current state (n_q, 3)."""
        return S_W + self.Q.sum(axis=0)


def solve_prescribed(m: FiniteMesh, st: ProblemState, U0: np.ndarray | None = None, tol: float = 1e-10,
                     max_iter: int = 30, increments: int = 1) -> tuple[np.ndarray, int]:
    """Newton for a problem with prescribed displacements only (st.prescribed, reached from the
    prescribed values of U0's state in ``increments`` equal steps) and no contact: the patch
    tests. Returns (U, total iterations)."""
    from dataclasses import replace

    from scipy.sparse.linalg import splu

    U = np.zeros(m.n_dofs) if U0 is None else np.array(U0, dtype=float)
    target = np.zeros(m.u_reduce.size) if st.prescribed is None else np.asarray(st.prescribed, dtype=float)
    total = 0
    for k in range(1, increments + 1):
        sk = replace(st, prescribed=target * (k / increments))
        scale = None
        for it in range(1, max_iter + 1):
            R, K, _, _ = assemble(m, U, sk)
            norm = float(np.abs(R).max())
            if scale is None:
                scale = max(norm, 1e-300)
            dU = splu(K.tocsc()).solve(-R)
            U += dU
            total += 1
            size = max(float(np.abs(U[:m.n_u]).max()), float(np.abs(target).max()), 1e-300)
            if float(np.abs(dU[:m.n_u]).max()) <= tol * size:
                break
        else:
            raise RuntimeError("Newton did not converge for the prescribed problem")
    return U, total


# ---------------------------------------------------------------------------------------------
# contact: semi-smooth Newton with Lagrange multipliers and the load constraint
# ---------------------------------------------------------------------------------------------

def _factorise(matrix: sparse.csc_matrix):
    """SuperLU of the symmetric saddle-point Newton matrix: minimum degree on A^T + A with the
    diagonal pivots preferred (symmetric mode) is 2-3 times faster than COLAMD with partial
    pivoting on these matrices; partial pivoting is the fallback when that fails."""
    from scipy.sparse.linalg import splu

    try:
        lu = splu(matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        probe = lu.solve(np.ones(matrix.shape[0]))
        if np.all(np.isfinite(probe)):
            return lu
    except RuntimeError:
        pass
    return splu(matrix, permc_spec="COLAMD")


class _ContactConstraints:
    """The discrete non-penetration constraints g_k(U, d) >= 0 of the contact face, written through
    'points' p on the face: phi_p = y_p - z(x_p + shift) - d at the point's current position
    (x_p, y_p) = (X_p + N_p . u_x, N_p . u_y), N the P2 interpolation from the face nodes, and
    g = Wmat phi (each constraint a weighted mean of point gaps, the rows of Wmat summing to 1).

    'nodes': a constraint at every face node (vertices and midsides), points = nodes, Wmat = I:
    contact_fe's node-to-surface discretisation. 'mortar': a constraint per face vertex k with the
    gap weighted by the P1 hat function psi_k over the two adjacent edges (4 Gauss points per
    edge), g_k = int psi_k phi dX / int psi_k dX: the segment-based (mortar) weighted gap with P1
    multipliers, whose nodal multipliers are those of a piecewise-linear pressure, so a positive
    pressure never needs a tensile nodal force (the node-to-surface P2 face needs one at the far
    vertex of a partly loaded edge). The multiplier lambda_k is the vertical force of constraint k,
    sum lambda = F_N, and the force on the rubber G^T lambda acts at every point along its local
    substrate normal (-z', 1) (frictionless).

    'nodes' is the default and the verified one. 'mortar' is experimental: on the multi-indenter's
    relaxed static indentation at 0.26 MPa it scatters by +-3 % between 32 and 96 elements per
    period where 'nodes' converges monotonically (0.4 %), and its vertex-based contact fraction is
    biased low on coarse meshes."""

    def __init__(self, m: FiniteMesh, mode: str):
        n = m.contact_x.size
        X = m.contact_x
        self.m, self.mode = m, mode
        if mode == "nodes":
            N = sparse.identity(n, format="csr")
            W = sparse.identity(n, format="csr")
            self.X_points = X.copy()
            self.weights = m.contact_w.copy()           # tributary lengths of the constraints
            self.where = np.arange(n)                   # the face node that locates each constraint
        elif mode == "mortar":
            if m.periodic:
                e0 = np.arange(0, n, 2)
                i0, i1, i2 = e0, (e0 + 1) % n, (e0 + 2) % n
                X2 = X[i2] + np.where(e0 + 2 >= n, m.length_m, 0.0)
                n_v = n // 2
                k0, k1 = e0 // 2, (e0 // 2 + 1) % n_v
            else:
                e0 = np.arange(0, n - 1, 2)
                i0, i1, i2 = e0, e0 + 1, e0 + 2
                X2 = X[i2]
                n_v = (n + 1) // 2
                k0, k1 = e0 // 2, e0 // 2 + 1
            g = np.polynomial.legendre.leggauss(4)
            sq, wq = g[0], g[1]
            n_e = e0.size
            N_nodes = np.stack([0.5 * sq * (sq - 1.0), 1.0 - sq * sq, 0.5 * sq * (sq + 1.0)])   # (3, 4)
            psi = np.stack([0.5 * (1.0 - sq), 0.5 * (1.0 + sq)])                                # (2, 4)
            half = 0.5 * (X2 - X[i0])                                                           # (n_e,)
            points = np.arange(n_e * 4).reshape(n_e, 4)
            rows = np.repeat(points[:, None, :], 3, axis=1)                                    # (n_e, 3, 4)
            cols = np.stack([i0, i1, i2], axis=1)[:, :, None].repeat(4, axis=2)
            vals = np.broadcast_to(N_nodes[None], (n_e, 3, 4))
            N = sparse.csr_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(n_e * 4, n))
            self.X_points = (X[i0][:, None] * N_nodes[0] + X[i1][:, None] * N_nodes[1]
                             + X2[:, None] * N_nodes[2]).ravel()
            wk = (half[:, None, None] * wq[None, None, :] * psi[None])                         # (n_e, 2, 4)
            krow = np.stack([k0, k1], axis=1)[:, :, None].repeat(4, axis=2)
            prow = np.repeat(points[:, None, :], 2, axis=1)
            W = sparse.csr_matrix((wk.ravel(), (krow.ravel(), prow.ravel())), shape=(n_v, n_e * 4))
            self.weights = np.asarray(W.sum(axis=1)).ravel()
            W = sparse.diags(1.0 / self.weights) @ W
            self.where = 2 * np.arange(n_v)
        else:
            raise ValueError("contact_points must be 'mortar' or 'nodes'")
        self.N, self.W = N.tocsr(), W.tocsr()
        Sx = sparse.csr_matrix((np.ones(n), (np.arange(n), m.contact_ux)), shape=(n, m.n_dofs))
        Sy = sparse.csr_matrix((np.ones(n), (np.arange(n), m.contact_uy)), shape=(n, m.n_dofs))
        self.Nx, self.Ny = (self.N @ Sx).tocsr(), (self.N @ Sy).tocsr()
        self.size = self.W.shape[0]
        self.face_dofs = np.concatenate([m.contact_ux, m.contact_uy])

    def points(self, U, shift):
        """(xi, y) of the points: substrate coordinate x_p + shift and height."""
        return self.X_points + self.Nx @ U + shift, self.Ny @ U


class _ContactNewton:
    """Solves one equilibrium state with the frictionless contact against z(x + shift) + d and
    sum lambda = F_N (see the module docstring)."""

    def __init__(self, m: FiniteMesh, profile, st: ProblemState, c_active: float, contact_points: str = "nodes"):
        self.m, self.profile, self.st, self.c = m, profile, st, float(c_active)
        self.h = 1e-6 * float(profile.period_m)
        self.iterations = 0
        self.tensile_max = 0.0          # largest tensile (negative) share of F_N accepted at a step
        self.tensile_limit = 0.10
        self._lu, self._lu_key, self._contracting = None, None, False
        self.factorisations = 0
        self.max_move = 0.25 * float(np.min(np.diff(m.contact_x)))
        self.cons = _ContactConstraints(m, contact_points)

    def geometry(self, U, shift, d):
        """(g, G, point data) at the state: the constraint gaps g (size n_c), their gradient G
        (n_c x n_dofs, CSR) and the points' (z', z'') for the forces and the Hessian."""
        c = self.cons
        xi, y = c.points(U, shift)
        z = np.asarray(self.profile.height(xi), float)
        dz = np.asarray(self.profile.slope(xi), float)
        d2z = (np.asarray(self.profile.slope(xi + self.h), float)
               - np.asarray(self.profile.slope(xi - self.h), float)) / (2.0 * self.h)
        g = c.W @ (y - z - d)
        G = (c.W @ (c.Ny - sparse.diags(dz) @ c.Nx)).tocsr()
        return g, G, dz, d2z

    def tangential_force(self, lam, dz) -> float:
        """x force on the substrate, sum over the points of their vertical force times z'."""
        return float((self.cons.W.T @ lam) @ dz)

    def _contact_hessian(self, lam, dz, d2z):
        """The second-order term of -lambda . g, in the tangent plane of the substrate: at a
        point the Hessian of -mu phi is mu z'' e_x e_x (mu = W^T lambda its vertical force);
        along the substrate's unit tangent t = (1, z')/sqrt(1 + z'^2) (the only direction in
        which it acts at a converged active point: the normal motion is fixed by the constraint)
        its value is mu z''/(1 + z'^2), so mu z''/(1 + z'^2) t t is used instead: the same reduced
        Hessian, hence the same quadratic convergence, without the large normal part that on
        steep, strongly curved flanks makes the Newton matrix nearly singular away from the
        solution."""
        c = self.cons
        mu = c.W.T @ lam
        coefficient = mu * d2z / (1.0 + dz * dz) ** 2
        T = (c.Nx + sparse.diags(dz) @ c.Ny).tocsr()       # (1, z') . (N u_x, N u_y)
        return (T.T @ sparse.diags(coefficient) @ T).tocsr()

    def solve(self, U, lam, d, shift, F_N, tol=1e-8, max_iter=100):
        """(U, lambda, d, iterations) at equilibrium; raises RuntimeError if Newton fails."""
        m = self.m
        nc = self.cons.size
        U, lam = U.copy(), lam.copy()
        g, G, dz, d2z = self.geometry(U, shift, d)
        active = (lam - self.c * g) > 0.0
        if not active.any():
            active[int(np.argmin(g))] = True
        length_scale = max(float(np.abs(U[:m.n_u]).max()), 1e-4 * float(self.profile.period_m))
        switches = np.zeros(nc, dtype=int)
        pinned = np.zeros(nc, dtype=bool)
        previous_norm = math.inf
        for it in range(1, max_iter + 1):
            key = active.tobytes()
            # chord steps: the factorisation of an earlier iteration (or time step) is reused while
            # the active set is the same and the residual still falls by 2x per iteration
            reuse = self._lu is not None and self._lu_key == key and self._contracting
            R, K, F, _ = assemble(m, U, self.st, matrix=not reuse)
            if not (F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0]).min() > 0.0:
                raise RuntimeError("contact Newton: an element inverted (J <= 0)")
            A = np.nonzero(active)[0]
            lam[~active] = 0.0
            nA = A.size
            r1 = R - G.T @ lam                 # internal minus contact forces
            r2 = -g[A]
            r3 = lam[A].sum() - F_N
            rhs = -np.concatenate([r1, r2, [r3]])
            norm = float(np.abs(rhs[:m.n_dofs]).max()) / F_N + float(np.abs(r2).max(initial=0.0)) / length_scale
            if reuse and norm > 0.5 * previous_norm:
                # not contracting: refactorise at this iterate
                self._contracting = False
                R, K, F, _ = assemble(m, U, self.st)
                reuse = False
            if not reuse:
                GA = G[A]
                one = sparse.csr_matrix(np.ones((nA, 1)))
                Jm = sparse.bmat([[K + self._contact_hessian(lam, dz, d2z), -GA.T, None], [-GA, None, one],
                                  [None, one.T, None]], format="csc")
                self._lu = _factorise(Jm)
                self._lu_key = key
                self._contracting = True
                self.factorisations += 1
            previous_norm = norm
            delta = self._lu.solve(rhs)
            if not np.all(np.isfinite(delta)):
                raise RuntimeError("contact Newton: singular or non-finite update")
            # damping: a Newton step that moves a face node by more than a quarter of the node
            # spacing (an active-set change far from the solution) is shortened, so that the
            # contact patch cannot run off the tip within one iteration
            move = float(np.abs(delta[self.cons.face_dofs]).max())
            alpha = min(1.0, self.max_move / move) if move > 0.0 else 1.0
            delta *= alpha
            dU = delta[:m.n_dofs]
            U += dU
            lam[A] += delta[m.n_dofs:m.n_dofs + nA]
            d += float(delta[-1])
            g, G, dz, d2z = self.geometry(U, shift, d)
            new_active = ((lam - self.c * g) > 0.0) | pinned
            small = (float(np.abs(dU[:m.n_u]).max()) < tol * length_scale
                     and float(np.abs(r1).max()) < 1e-6 * F_N + tol * F_N)
            self.iterations += 1
            if np.array_equal(new_active, active) and small and alpha == 1.0:
                lam[~active] = 0.0
                tensile = float(-lam[lam < 0.0].sum()) / F_N
                if tensile > self.tensile_limit:
                    raise RuntimeError(f"contact Newton: tensile contact forces {tensile:.1%} of the load")
                self.tensile_max = max(self.tensile_max, tensile)
                return U, lam, d, it
            # A constraint that keeps switching (active only with a tensile force, violated when
            # released) makes the active-set iteration cycle (it converges only for M-matrix-like
            # compliances). After three releases it is held active; the others stay free, and
            # its tensile force is accepted while the tensile total stays below
            # ``tensile_limit`` of the load (recorded in tensile_max). With the mortar
            # constraints this is rare; with 'nodes' it is the P2 face's node-to-surface artefact.
            released = active & ~new_active
            switches[released] += 1
            pinned |= switches >= 3
            active = new_active | pinned
            if not active.any():
                active[int(np.argmin(g))] = True
        raise RuntimeError(f"contact Newton did not converge in {max_iter} iterations (shift {shift:g} m)")


def _block_setup(profile, block, yeoh, resolution, block_length_m, mesh):
    if block.height_m is None:
        raise ValueError("the FE method needs a finite block height")
    if getattr(block, "bulk", "elastic") != "elastic":
        raise ValueError("the FE method models an elastic bulk modulus (bulk='elastic')")
    G0, g, tau, g_inf = prony_for_time_domain(block.material)
    if not G0 * g_inf > 0.0:
        raise ValueError("the finite-strain FE method needs a long-term modulus G0 g_inf > 0")
    if yeoh is None:
        yeoh = Yeoh.neo_hooke(G0 * g_inf)
    period = float(profile.period_m)
    periodic = block_length_m is None
    length = period if periodic else float(block_length_m)
    if mesh is None:
        n_x = resolution.elements_per_period if periodic else max(2, int(math.ceil(
            resolution.elements_per_period * length / period)))
        mesh = build_finite_mesh(length, float(block.height_m), n_x, periodic, growth=resolution.growth)
    # the bulk modulus from the block's Poisson ratio at the relaxed small-strain shear modulus
    nu = block.poisson
    bulk = math.inf if nu >= 0.5 else 2.0 * yeoh.shear_modulus * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu))
    return mesh, yeoh, bulk, (G0, g, tau, g_inf), period, length


def _static_contact(mesh, profile, yeoh, bulk, normal_force, shift=0.0, start=None, start_force=0.0,
                    contact_points="nodes"):
    """Relaxed equilibrium under the load F_N (N/m), load-stepped (adaptive increments) from the
    first touch of the highest tip, or from ``start`` = (U, lambda, d) at ``start_force``.
    Returns ((U, lambda, d), Newton iterations)."""
    st = ProblemState(yeoh, bulk)
    solver = _ContactNewton(mesh, profile, st, c_active=yeoh.shear_modulus, contact_points=contact_points)
    solver.max_move *= 4.0   # load increments move the surface by many node spacings
    if start is None:
        U = np.zeros(mesh.n_dofs)
        z = profile.height(mesh.contact_x[solver.cons.where] + shift)
        tip = int(np.argmax(z))
        lam = np.zeros(solver.cons.size)
        lam[tip] = 1.0
        d = -float(z[tip])
        done, step = 0.0, 0.05 * normal_force
    else:
        U, lam, d = (np.array(a, dtype=float) if i < 2 else float(a) for i, a in enumerate(start))
        done = float(start_force)
        step = normal_force - done if done > 0.0 else 0.05 * normal_force
    while done < normal_force * (1.0 - 1e-14):
        target = min(normal_force, done + step)
        lam_try = lam * (target / lam.sum()) if lam.sum() > 0.0 else lam
        try:
            U_new, lam_new, d_new, _ = solver.solve(U, lam_try, d, shift, target)
        except (RuntimeError, ValueError, FloatingPointError):
            step *= 0.5
            if step < 1e-4 * normal_force:
                raise
            continue
        U, lam, d, done = U_new, lam_new, d_new, target
        step *= 2.0
    return (U, lam, d), solver.iterations


def _edge_offset(p_edge: float, p_inner: float) -> float:
    drop = p_inner * p_inner - p_edge * p_edge
    if drop <= 0.0:
        return 0.5
    return float(min(1.0, p_edge * p_edge / drop))


def _points_contact_fraction(x: np.ndarray, p: np.ndarray, length: float, periodic: bool) -> float:
    """Contact length in the current x over the undeformed length L from the contact points'
    current positions x (sorted) and pressures p: each run's ends are placed between its last
    loaded and the first free point by the square-root edge law of a smooth contact edge (as
    contact.spectral.contact_fraction, with the current spacings); a single loaded point counts
    its tributary length; on a finite block a run reaching the block's end ends there."""
    n = p.size
    on = p > 0.0
    if not on.any():
        return 0.0
    if periodic and on.all():
        return 1.0
    if periodic:
        start = int(np.argmin(on))
        order = (np.arange(n) + start) % n
        xs = x[order] + np.where(order < start, length, 0.0)
        ps = p[order]
        left_pad, right_pad = xs[-1] - length, xs[0] + length
    else:
        xs, ps = x, p
        left_pad, right_pad = xs[0], xs[-1]
    ext = np.concatenate([[left_pad], xs, [right_pad]])
    ons = ps > 0.0
    total, j = 0.0, 0
    while j < n:
        if not ons[j]:
            j += 1
            continue
        a = j
        while j + 1 < n and ons[j + 1]:
            j += 1
        b = j
        left_cell = ext[a + 1] - ext[a]
        right_cell = ext[b + 2] - ext[b + 1]
        if b == a:
            total += 0.5 * (left_cell + right_cell)
        else:
            total += (xs[b] - xs[a]) + _edge_offset(ps[a], ps[a + 1]) * left_cell \
                + _edge_offset(ps[b], ps[b - 1]) * right_cell
        j += 1
    return float(total / length)


def _face_integrals(mesh: FiniteMesh, x: np.ndarray, depth: np.ndarray):
    """(int depth dx over the current face, current tributary lengths of the nodes): each face edge
    (vertex, midside, vertex) is quadratic in its local coordinate s in [-1, 1]; 3-point Gauss."""
    n = x.size
    if mesh.periodic:
        idx = np.arange(0, n, 2)
        i0, i1, i2 = idx, (idx + 1) % n, (idx + 2) % n
        x2 = x[i2] + np.where(idx + 2 >= n, mesh.length_m, 0.0)
    else:
        idx = np.arange(0, n - 1, 2)
        i0, i1, i2 = idx, idx + 1, idx + 2
        x2 = x[i2]
    s = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
    gw = np.array([5.0, 8.0, 5.0]) / 9.0
    N = np.stack([0.5 * s * (s - 1.0), 1.0 - s * s, 0.5 * s * (s + 1.0)])        # (3 nodes, 3 points)
    dN = np.stack([s - 0.5, -2.0 * s, s + 0.5])
    X = np.stack([x[i0], x[i1], x2])                                                # (3, n_edges)
    D = np.stack([depth[i0], depth[i1], depth[i2]])
    jac = np.einsum("ak,ae->ke", dN, X)                                             # (3 points, n_edges)
    integral = float(np.einsum("k,ak,ae,ke->", gw, N, D, jac))
    w_cur = np.zeros(n)
    for a, ia in enumerate((i0, i1, i2)):
        np.add.at(w_cur, ia, np.einsum("k,k,ke->e", gw, N[a], jac))
    return integral, w_cur


def solve_fe_finite_sliding(profile, block, pressure_Pa: float, speed_m_s: float,
                            resolution: FEResolution = FEResolution(), block_length_m: float | None = None,
                            yeoh: Yeoh | None = None, max_periods: int = 20, min_periods: int = 3,
                            steady_tol: float = 1e-3, relax_means: bool = True,
                            mesh: FiniteMesh | None = None, contact_points: str = "nodes") -> FESliding:
    """The sliding contact at one speed, finite strain (module docstring); arguments as
    ``contact.fe.solve_fe_sliding`` plus ``yeoh``: the relaxed Yeoh energy (``Yeoh``, Pa; None =
    neo-Hooke with the block's relaxed shear modulus G0 g_inf). The Prony series of
    ``block.material`` supplies g_i, tau_i and g_inf (its G0 is not used: the instantaneous energy is
    W / g_inf, so G0 = 2 C10 / g_inf, the thesis' convention)."""
    t0 = time.perf_counter()
    if not pressure_Pa > 0.0:
        raise ValueError(f"nominal pressure must be > 0 Pa, got {pressure_Pa}")
    if not speed_m_s > 0.0:
        raise ValueError(f"the FE method needs a positive speed, got {speed_m_s}")
    mesh, yeoh, bulk, (G0, g, tau, g_inf), period, length = _block_setup(profile, block, yeoh, resolution,
                                                                          block_length_m, mesh)
    steps = int(resolution.steps_per_period)
    dt = period / (speed_m_s * steps)
    normal_force = pressure_Pa * length
    (U, lam, d), _ = _static_contact(mesh, profile, yeoh, bulk, normal_force, contact_points=contact_points)

    R, _, F, S_W = assemble(mesh, U, ProblemState(yeoh, bulk), matrix=False)
    n_q = mesh.n_q
    arms = SimoArms(g, tau, g_inf, dt, _voigt(S_W).reshape(n_q, 3))
    E_old = green_lagrange(F).reshape(n_q, 3)
    st = ProblemState(yeoh, bulk, arms.factor, None)
    solver = _ContactNewton(mesh, profile, st, c_active=yeoh.shear_modulus * arms.factor,
                            contact_points=contact_points)
    where, w_points = solver.cons.where, solver.cons.weights
    face = solver.cons.face_dofs
    thirds = np.minimum((3.0 * mesh.centroid_x / length).astype(int), 2)
    W = mesh.weights
    top = float(profile.top_m)
    Q_sum = np.zeros_like(arms.Q)

    record = PeriodRecord(normal_force, period)
    steady, change, n_done = False, math.inf, 0
    density_last = np.zeros(n_q)
    U_prev = U.copy()
    pos_old = U[face]
    _, G, dz, _ = solver.geometry(U, 0.0, d)
    f_old = (G.T @ lam)[face]
    for p in range(1, max_periods + 1):
        force_x = np.empty(steps)
        area = np.empty(steps)
        approach = np.empty(steps)
        depth_mean = np.empty(steps)
        dissipated = np.zeros(3)
        density_period = np.zeros(n_q)
        work = 0.0
        Q_sum[:] = 0.0
        for s in range(1, steps + 1):
            shift = speed_m_s * dt * ((p - 1) * steps + s)
            st.history = arms.history()
            guess = U + 0.5 * (U - U_prev) if (p, s) != (1, 1) else U
            U_prev = U
            U, lam, d, _ = solver.solve(guess, lam, d, shift, normal_force)
            R, _, F, S_W = assemble(mesh, U, ProblemState(yeoh, bulk), matrix=False)
            E_new = green_lagrange(F).reshape(n_q, 3)
            density = arms.advance(_voigt(S_W).reshape(n_q, 3), E_new - E_old)
            E_old = E_new
            Q_sum += arms.Q
            density_period += density
            dissipated += np.bincount(thirds, weights=density * W, minlength=3)
            _, G, dz, _ = solver.geometry(U, shift, d)
            force_x[s - 1] = solver.tangential_force(lam, dz)
            pos = U[face]
            f_new = (G.T @ lam)[face]
            work += 0.5 * float((f_new + f_old) @ (pos - pos_old))
            pos_old, f_old = pos, f_new
            approach[s - 1] = d
            x_cur = mesh.contact_x + U[mesh.contact_ux]
            depth = top - (U[mesh.contact_uy] - d)
            integral, _ = _face_integrals(mesh, x_cur, depth)
            depth_mean[s - 1] = integral / length
            area[s - 1] = _points_contact_fraction(x_cur[where], lam / w_points, length, mesh.periodic)
        if relax_means:
            arms.Q -= Q_sum / steps
        n_done = p
        record.add(force_x, dissipated, work, area, approach, depth_mean)
        density_last = density_period
        change = record.change()
        if p >= min_periods and change < steady_tol:
            steady = True
            break

    x_cur = (mesh.contact_x + U[mesh.contact_ux])[where]
    shift = speed_m_s * dt * n_done * steps
    z_last = np.asarray(profile.height(x_cur + shift), float)
    surface = (U[mesh.contact_uy] - d)[where]
    below = top - surface
    state = FESliding(
        speed_m_s=float(speed_m_s), **record.result_fields(), periods=n_done, steady=steady, steady_change=change,
        dissipation_split=None if mesh.periodic else record.split(), x_m=x_cur, z_m=z_last,
        pressure_Pa=lam / w_points,
        surface_m=surface, indentation_amplitude_m=0.5 * float(below.max() - below.min()),
        indentation_max_m=float(below.max()), indentation_cavity_m=float(below[int(np.argmin(z_last))]),
        n_dofs=mesh.n_dofs, steps=n_done * steps, wall_time_s=time.perf_counter() - t0, resolution=resolution,
        dissipation_profile=dissipation_by_depth(mesh, density_last * speed_m_s / period))
    # diagnostics beyond FESliding's fields (plain attributes, ignored by its users)
    state.contact_tensile_max = solver.tensile_max
    state.factorisations = solver.factorisations
    state.finite_strain = True
    return state


def solve_fe_finite_static(profile, block, pressures_Pa: Sequence[float], resolution: FEResolution = FEResolution(),
                           block_length_m: float | None = None, yeoh: Yeoh | None = None,
                           mesh: FiniteMesh | None = None, contact_points: str = "nodes") -> list[dict]:
    """The static indentation (load only) at each nominal pressure with the relaxed Yeoh energy
    (the end state of an infinitely long hold), substrate at x = 0, finite strain; each pressure
    continues from the previous one (sort them ascending for the cheapest path). Per pressure:
    {pressure_Pa, indentation_m (mean depth of the deformed surface below the tip plane over the
    current x), contact_area_fraction, approach_m, newton_iterations}."""
    mesh, yeoh, bulk, _, period, length = _block_setup(profile, block, yeoh, resolution, block_length_m, mesh)
    top = float(profile.top_m)
    cons = _ContactConstraints(mesh, contact_points)
    where, w_points = cons.where, cons.weights
    out = []
    state = None
    done = 0.0
    for pressure in pressures_Pa:
        if not pressure > 0.0:
            raise ValueError(f"nominal pressure must be > 0 Pa, got {pressure}")
        if state is None or pressure < done:
            state, iterations = _static_contact(mesh, profile, yeoh, bulk, float(pressure) * length,
                                                contact_points=contact_points)
        else:
            state, iterations = _static_contact(mesh, profile, yeoh, bulk, float(pressure) * length, start=state,
                                                start_force=done * length, contact_points=contact_points)
        done = float(pressure)
        U, lam, d = state
        x_cur = mesh.contact_x + U[mesh.contact_ux]
        depth = top - (U[mesh.contact_uy] - d)
        integral, _ = _face_integrals(mesh, x_cur, depth)
        out.append({"pressure_Pa": float(pressure), "indentation_m": integral / length,
                    "contact_area_fraction": _points_contact_fraction(x_cur[where], lam / w_points, length,
                                                                      mesh.periodic),
                    "approach_m": float(d), "newton_iterations": int(iterations)})
    return out
