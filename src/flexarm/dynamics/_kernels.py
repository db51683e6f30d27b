"""Numba kernels of the assembled model: M(q), h(q, qd), g(q) and forward dynamics.

One source of truth for the equations of motion (MODEL.md §4)

    M(q) qdd + h(q, qd) + D qd + K q + g(q) = Q u.

Every kernel is ``@numba.njit(cache=True)``; the plain NumPy version of each is its
``.py_func`` attribute (used as the baseline of the benchmarks and in debugging).

Formulation
-----------
All 2x2 matrices of the kinematics (MODEL.md §3) have the form ``a I + b S`` with
``S = [[0, -1], [1, 0]]``; they commute with one another and act on the plane like the
complex number ``a + i b``. With ``e_k = y'_k(l_k)`` and
``Theta_i = sum_{k<=i} theta_k``

    W_i = exp(i Theta_i) prod_{k<i} (1 + i e_k),
    r_{i+1} = r_i + W_i (l_i + i y_i(l_i)),   p_i(x) = r_i + W_i (x + i y_i(x)).

The Jacobian of a point of link i is ``J_i(x) = A_i + x B_i + sum_j phi_ij(x) C_ij``
(complex rows of length n_q) with ``A_i = dr_i/dq``, ``B_i = dW_i/dq`` and
``C_ij = i (delta_ij B_i + W_i e_(ij))``. For a holonomic point ``p(q)`` Lagrange's
equations give ``M = Re(J^H m J)`` and ``h = Re(J^H m Jdot qd)``; integrating over
the link leaves only the modal integrals (``int rho``, ``int rho x``, ``int rho x^2``,
``int rho phi_j``, ``int rho x phi_j``, ``int rho phi_j phi_k``) in the link Gram matrix
``G``. Hub and payload masses are point masses (entries of ``G``); the hub, rotor and
payload inertias turn with angles linear in ``q`` and add constant terms to ``M`` only.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from flexarm._typing import FloatArray

__all__ = [
    "KernelParams",
    "bias_forces",
    "forward_dynamics",
    "gravity_forces",
    "mass_matrix",
    "model_terms",
]


class KernelParams(NamedTuple):
    """Packed parameters of an assembled arm, as the kernels take them.

    ``n`` links, ``N = n_q`` coordinates, ``mmax = max(1, max_i m_i)``; per-link modal
    arrays are zero-padded to ``mmax``.

    Attributes
    ----------
    lengths : ndarray, shape (n,)
        Link lengths ``l_i`` [m].
    linear_density : ndarray, shape (n,)
        ``rho_i`` [kg/m].
    hub_mass : ndarray, shape (n,)
        ``m_hi`` [kg] (hub 1 sits on the base and has no effect).
    hub_inertia : ndarray, shape (n,)
        ``J_hi`` [kg m^2] on the bracket angle ``alpha_i0``.
    rotor_inertia : ndarray, shape (n,)
        ``J_ri`` [kg m^2] on the frame angle ``Phi_i``.
    payload_mass, payload_inertia : float
        ``m_p`` [kg] at ``r_{n+1}``, ``J_p`` [kg m^2] on ``alpha_p``.
    gravity : float
        Acceleration of gravity along -Y0 [m/s^2].
    n_modes : ndarray of int64, shape (n,)
        Modes kept per link ``m_i``.
    offsets : ndarray of int64, shape (n,)
        Index in ``q`` of ``delta_i1``.
    tip_value, tip_slope, base_slope : ndarray, shape (n, mmax)
        ``phi_ij(l_i)`` [-], ``phi_ij'(l_i)`` [1/m], ``phi_ij'(0)`` [1/m].
    int_rho_phi, int_rho_x_phi : ndarray, shape (n, mmax)
        ``int rho phi_ij dx`` [kg], ``int rho x phi_ij dx`` [kg m].
    int_rho_phi_phi : ndarray, shape (n, mmax, mmax)
        ``int rho phi_ij phi_ik dx`` [kg].
    stiffness_diag, damping_diag : ndarray, shape (N,)
        Diagonals of ``K`` [N/m] and ``D`` [N s/m]; zero on the joint rows.
    """

    lengths: FloatArray
    linear_density: FloatArray
    hub_mass: FloatArray
    hub_inertia: FloatArray
    rotor_inertia: FloatArray
    payload_mass: float
    payload_inertia: float
    gravity: float
    n_modes: np.ndarray
    offsets: np.ndarray
    tip_value: FloatArray
    tip_slope: FloatArray
    base_slope: FloatArray
    int_rho_phi: FloatArray
    int_rho_x_phi: FloatArray
    int_rho_phi_phi: FloatArray
    stiffness_diag: FloatArray
    damping_diag: FloatArray


@numba.njit(cache=True)
def _assemble(q, qd, p, M, h, g, want_h):
    """Fill ``M`` (N, N), ``h`` (N,) and ``g`` (N,) in place (zeroed by the caller)."""
    n = p.lengths.shape[0]
    N = q.shape[0]
    mmax = p.tip_value.shape[1]
    A = np.zeros(N, np.complex128)  # dr_i/dq
    a = 0j  # bias acceleration of r_i (qdd = 0)
    dlogW = np.zeros(N, np.complex128)  # (dW_i/dq) / W_i
    gphi = np.zeros(N)  # dPhi_i/dq
    theta_sum = 0.0
    prod_e = 1.0 + 0j
    om = 0j  # Wdot_i / W_i
    extra = 0j  # sum_k edot_k^2 / (1 + i e_k)^2
    Z = np.zeros((mmax + 2, N), np.complex128)
    z = np.zeros(mmax + 2, np.complex128)
    G = np.zeros((mmax + 2, mmax + 2))
    GZ = np.zeros((mmax + 2, N), np.complex128)
    grav = p.gravity
    for i in range(n):
        m = p.n_modes[i]
        off = p.offsets[i]
        r = m + 2
        theta_sum += q[i]
        dlogW[i] += 1j
        om += 1j * qd[i]
        gphi[i] += 1.0
        W = np.exp(1j * theta_sum) * prod_e
        Wd = W * om
        b = W * (om * om + extra)
        for c in range(N):
            Z[0, c] = A[c]
            Z[1, c] = W * dlogW[c]
        z[0] = a
        z[1] = b
        for j in range(m):
            dj = q[off + j]
            ddj = qd[off + j]
            for c in range(N):
                Z[2 + j, c] = 1j * dj * Z[1, c]
            Z[2 + j, off + j] += 1j * W
            z[2 + j] = 1j * (2.0 * ddj * Wd + dj * b)
        # link Gram matrix: int rho [1, x, phi_j]^T [1, x, phi_k] dx + point masses
        rho = p.linear_density[i]
        L = p.lengths[i]
        G[0, 0] = rho * L + p.hub_mass[i]  # hub i sits at r_i (J = A_i)
        G[0, 1] = 0.5 * rho * L * L
        G[1, 0] = G[0, 1]
        G[1, 1] = rho * L**3 / 3.0
        for j in range(m):
            G[0, 2 + j] = p.int_rho_phi[i, j]
            G[2 + j, 0] = G[0, 2 + j]
            G[1, 2 + j] = p.int_rho_x_phi[i, j]
            G[2 + j, 1] = G[1, 2 + j]
            for k in range(m):
                G[2 + j, 2 + k] = p.int_rho_phi_phi[i, j, k]
        if i == n - 1 and p.payload_mass != 0.0:
            # payload at r_{n+1} = p_n(l_n): J = A + l B + sum_j phi_j(l) C_j
            mp = p.payload_mass
            for s in range(r):
                vs = 1.0 if s == 0 else (L if s == 1 else p.tip_value[i, s - 2])
                for t in range(r):
                    vt = 1.0 if t == 0 else (L if t == 1 else p.tip_value[i, t - 2])
                    G[s, t] += mp * vs * vt
        # M += Re(Z^H G Z), h += Re(Z^H G z), g += grav Im(G[0] Z)
        for s in range(r):
            for c in range(N):
                acc = 0j
                for t in range(r):
                    acc += G[s, t] * Z[t, c]
                GZ[s, c] = acc
        for c1 in range(N):
            for c2 in range(c1, N):
                acc2 = 0.0
                for s in range(r):
                    zs = Z[s, c1]
                    gz = GZ[s, c2]
                    acc2 += zs.real * gz.real + zs.imag * gz.imag
                M[c1, c2] += acc2
        if want_h:
            for s in range(r):
                acc = 0j
                for t in range(r):
                    acc += G[s, t] * z[t]
                for c in range(N):
                    zs = Z[s, c]
                    h[c] += zs.real * acc.real + zs.imag * acc.imag
        if grav != 0.0:
            for c in range(N):
                g[c] += grav * GZ[0, c].imag
        # hub inertia on alpha_i0 = Phi_i + y_i'(0); rotor inertia on Phi_i
        jh = p.hub_inertia[i]
        jr = p.rotor_inertia[i]
        if jh != 0.0 or jr != 0.0:
            galpha = gphi.copy()
            for j in range(m):
                galpha[off + j] += p.base_slope[i, j]
            for c1 in range(N):
                for c2 in range(c1, N):
                    M[c1, c2] += jh * galpha[c1] * galpha[c2] + jr * gphi[c1] * gphi[c2]
        # frame of link i+1: r_{i+1} = J_i(l_i), E_i = 1 + i e_i
        for c in range(N):
            acc = Z[0, c] + L * Z[1, c]
            for j in range(m):
                acc += p.tip_value[i, j] * Z[2 + j, c]
            A[c] = acc
        acc = z[0] + L * z[1]
        for j in range(m):
            acc += p.tip_value[i, j] * z[2 + j]
        a = acc
        e = 0.0
        ed = 0.0
        for j in range(m):
            e += p.tip_slope[i, j] * q[off + j]
            ed += p.tip_slope[i, j] * qd[off + j]
        E = 1.0 + 1j * e
        for j in range(m):
            dlogW[off + j] += 1j * p.tip_slope[i, j] / E
            gphi[off + j] += p.tip_slope[i, j]
        om += 1j * ed / E
        extra += ed * ed / (E * E)
        prod_e *= E
    # payload inertia on alpha_p = Phi_n + y_n'(l_n) (gphi now includes e_n)
    jp = p.payload_inertia
    if jp != 0.0:
        for c1 in range(N):
            for c2 in range(c1, N):
                M[c1, c2] += jp * gphi[c1] * gphi[c2]
    for c1 in range(N):
        for c2 in range(c1 + 1, N):
            M[c2, c1] = M[c1, c2]


@numba.njit(cache=True)
def mass_matrix(q, params):
    """Mass matrix ``M(q)`` [kg, kg m, kg m^2], shape (N, N), of (21).

    Parameters
    ----------
    q : ndarray, shape (N,)
        Generalised coordinates [rad, m].
    params : KernelParams
        Packed model parameters (``ArmModel.kernel_params``).
    """
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    _assemble(q, np.zeros(N), params, M, h, g, False)
    return M


@numba.njit(cache=True)
def bias_forces(q, qd, params):
    """Coriolis and centrifugal vector ``h(q, qd)`` [N m, N], shape (N,).

    ``h = dM/dt qd - 1/2 d(qd^T M qd)/dq`` (MODEL.md §4).
    """
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    _assemble(q, qd, params, M, h, g, True)
    return h


@numba.njit(cache=True)
def gravity_forces(q, params):
    """Gravity vector ``g(q) = dV_g/dq`` [N m, N], shape (N,); zero without gravity."""
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    _assemble(q, np.zeros(N), params, M, h, g, False)
    return g


@numba.njit(cache=True)
def model_terms(q, qd, params):
    """``(M, h, g)`` in one pass; shapes (N, N), (N,), (N,)."""
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    _assemble(q, qd, params, M, h, g, True)
    return M, h, g


@numba.njit(cache=True)
def _cholesky_solve(A, b):
    """Solve ``A x = b`` for symmetric positive definite ``A`` (overwritten)."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        if s <= 0.0:
            return np.full(n, np.nan)
        d = np.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    x = b.copy()
    for i in range(n):
        s = x[i]
        for k in range(i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= A[k, i] * x[k]
        x[i] = s / A[i, i]
    return x


@numba.njit(cache=True)
def forward_dynamics(q, qd, u, free, params):
    """Accelerations ``qdd`` [rad/s^2, m/s^2], shape (N,), of the free coordinates.

    Solves ``M_ff qdd_f = (Q u - h - D qd - K q - g)_f`` by Cholesky; held coordinates
    (``free[k]`` False) get ``qdd_k = 0`` (their rows become constraints).

    Parameters
    ----------
    q, qd : ndarray, shape (N,)
        Coordinates [rad, m] and rates [rad/s, m/s].
    u : ndarray, shape (n,)
        Joint torques [N m].
    free : ndarray of bool, shape (N,)
        Which coordinates are free.
    params : KernelParams
        Packed model parameters.

    Returns
    -------
    ndarray, shape (N,)
        ``qdd``; all NaN if ``M_ff`` is not positive definite.
    """
    N = q.shape[0]
    n = u.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    _assemble(q, qd, params, M, h, g, True)
    rhs = np.empty(N)
    for k in range(N):
        rhs[k] = -h[k] - g[k] - params.damping_diag[k] * qd[k]
        rhs[k] -= params.stiffness_diag[k] * q[k]
    for k in range(n):
        rhs[k] += u[k]
    nf = 0
    for k in range(N):
        if free[k]:
            nf += 1
    idx = np.empty(nf, np.int64)
    c = 0
    for k in range(N):
        if free[k]:
            idx[c] = k
            c += 1
    Mf = np.empty((nf, nf))
    bf = np.empty(nf)
    for s in range(nf):
        bf[s] = rhs[idx[s]]
        for t in range(nf):
            Mf[s, t] = M[idx[s], idx[t]]
    xf = _cholesky_solve(Mf, bf)
    qdd = np.zeros(N)
    for s in range(nf):
        qdd[idx[s]] = xf[s]
    return qdd
