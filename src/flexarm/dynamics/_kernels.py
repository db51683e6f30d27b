"""The one numba assembler of the model: M(q), h(q, qd), g(q) for every kinematics.

One source of truth for the equations of motion (MODEL.md §4)

    M(q) qdd + h(q, qd) + D qd + K q + g(q) = Q u

for MODEL.md §3's small-slope kinematics and for the kinematics consistent to second
order in the slopes (``kinematics="consistent"``, ``"rotation"``, ``"foreshortening"``;
docs/investigations/free_shaft_nonlinearity.md). The kinematics is data: two flags of
the packed parameters (:class:`KernelParams`), read by the one assembler
:func:`_assemble`. The entry points (``mass_matrix``, ``forward_dynamics``, ...) are
in :mod:`flexarm.dynamics._entry`; the node rule of the consistent kinematics is
:func:`flexarm.dynamics._consistent.consistent_params`.

Every kernel is ``@numba.njit(cache=True)``; the plain NumPy version of each is its
``.py_func`` attribute (used as the baseline of the benchmarks and in debugging).

Formulation
-----------
Complex numbers stand for plane vectors. A point of link i is ``p = r_i + W_i z(x)``
with ``z = x - s(x) + i y(x)``, ``y = phi^T delta_i``, the axial foreshortening
``s = 1/2 delta_i^T G_i(x) delta_i``, ``G_i(x) = int_0^x phi' phi'^T`` (zero without
the ``foreshortening`` flag), and ``W_i = exp(i Theta_i) prod_{k<i} E_k`` with
``E_k = 1 + i e_k`` (MODEL.md §3) or ``exp(i e_k)`` (the ``rotation`` flag),
``e_k = y_k'(l_k)``, ``Theta_i = sum_{k<=i} theta_k``. Its Jacobian (a complex row
over ``q``) is ``J = A_i + z B_i + W_i sum_j dz_j e_j`` with ``A_i = dr_i/dq``,
``B_i = dW_i/dq = W_i L_i`` and ``dz_j = -(G delta)_j + i phi_j``; the bias
acceleration (``qdd = 0``) is ``a = a_r + b z + W zeta``, ``zeta = 2 om zdot +
zddot|_(qdd=0)``, ``om = Wdot / W``, ``b = Wddot|_(qdd=0)``. Lagrange's equations of
the holonomic points give ``M = sum m Re(J^H J)``, ``h = sum m Re(J^H a)``,
``g = grav sum m Im(J)``. Per link the sums reduce to a few integrals (``int rho z``,
``int rho |z|^2``, ``int rho dz_j``, ``int rho conj(z) dz_j``,
``int rho Re(conj(dz_j) dz_k)`` and the matching bias integrals):

* without foreshortening ``z`` is linear in ``delta`` and they are closed forms of the
  link's Gram matrix ``int rho u u^T`` (``u = [1, x, phi_1..phi_m]``), computed once
  when the model is assembled, hub mass (at ``z = 0``) and payload (at ``x = l_n``)
  included: the constant per-link block;
* with it they are sums over the link's quadrature nodes, the hub and the payload
  being two more nodes (weight = mass).

The hub, rotor and payload inertias turn with angles linear in ``q`` and add constant
terms to ``M`` only. ``M`` is filled in its lower triangle (the entry points mirror
it); the cost is ``O(n N^2)`` plus ``O(nodes m^2)`` per link with foreshortening.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numba
import numpy as np

from flexarm._typing import FloatArray
from flexarm.modal.shapes import LinkModes

__all__ = ["KernelParams", "LinkBlock", "link_block", "pack_params"]

# ------------------------------------------------------------------ the layout
# ``ints`` (int64): a header, then one record per link, then the (row, col) of the
# non-zeros of K and of D. ``real`` (float64): the arm's scalars, then one block per
# link, then the link's nodes, then the values of K's and D's non-zeros.
_N_LINKS, _N_Q, _FLAGS, _NNZ_K, _NNZ_D, _COO, _KVAL, _DVAL = range(8)
_HEADER = 8
_REC = 5  # per link: n_modes, offset in q, block start, node start, node count
_ROTATION, _FORESHORTENING = 1, 2  # bits of ints[_FLAGS]
# per link block in ``real``: the scalars, then tip_value, tip_slope, base_slope
# (m each), tip_gram (m, m), gram (m + 2, m + 2)
_L, _RHO, _HUB_MASS, _HUB_INERTIA, _ROTOR_INERTIA = range(5)
_BLOCK_SCALARS = 5
# ``real`` starts with the payload mass and inertia and gravity
_PAYLOAD_MASS, _PAYLOAD_INERTIA, _GRAVITY = range(3)
_GLOBALS = 3


class LinkBlock(NamedTuple):
    """One link's constant data, as :func:`pack_params` takes them (Python side).

    Attributes
    ----------
    length, linear_density : float
        ``l_i`` [m], ``rho_i`` [kg/m].
    hub_mass, hub_inertia, rotor_inertia : float
        ``m_hi`` [kg] at ``r_i``; ``J_hi`` [kg m^2] on the bracket angle
        ``alpha_i0 = Phi_i + y_i'(0)``, ``J_ri`` on the frame angle ``Phi_i``.
    tip_value, tip_slope, base_slope : ndarray, shape (m,)
        ``phi_ij(l_i)`` [-], ``phi_ij'(l_i)``, ``phi_ij'(0)`` [1/m].
    tip_gram : ndarray, shape (m, m)
        ``G_i(l_i) = int_0^l_i phi_i' phi_i'^T dx`` [1/m].
    gram : ndarray, shape (m + 2, m + 2)
        ``int rho u u^T dx`` [kg, kg m, kg m^2] with ``u = [1, x, phi_1..phi_m]``,
        without the hub and payload masses (:func:`pack_params` adds them).
    node_x, node_weight : ndarray, shape (k,)
        Quadrature abscissae [m] and mass weights ``rho w_g`` [kg] (empty: none).
    node_phi : ndarray, shape (k, m)
        ``phi_ij(x_g)`` [-].
    node_gram : ndarray, shape (k, m, m)
        ``G_i(x_g)`` [1/m].
    """

    length: float
    linear_density: float
    hub_mass: float
    hub_inertia: float
    rotor_inertia: float
    tip_value: FloatArray
    tip_slope: FloatArray
    base_slope: FloatArray
    tip_gram: FloatArray
    gram: FloatArray
    node_x: FloatArray
    node_weight: FloatArray
    node_phi: FloatArray
    node_gram: FloatArray


class KernelParams(NamedTuple):
    """Packed parameters of an assembled arm: two flat arrays, as the kernels take them.

    Built by :func:`pack_params` (the layout is this module's ``_*`` constants). Two
    arrays instead of one per quantity: a compiled call passing them takes and
    releases two references, not ~25. The properties below read them back (Python
    side only).

    Attributes
    ----------
    ints : ndarray of int64
        Sizes, flags, per-link records (modes, offset in ``q``, block and node
        starts in ``real``) and the positions of the non-zeros of ``K`` and ``D``.
    real : ndarray of float64
        Payload and gravity, per-link blocks (:class:`LinkBlock`, Gram matrix with hub
        and payload masses included), nodes, and the non-zeros of ``K`` and ``D``.
    """

    ints: np.ndarray
    real: FloatArray

    # ------------------------------------------------- read back (Python side)
    @property
    def n_links(self) -> int:
        """Number of links n."""
        return int(self.ints[_N_LINKS])

    @property
    def n_q(self) -> int:
        """Number of coordinates N."""
        return int(self.ints[_N_Q])

    def _record(self, i: int, k: int) -> int:
        return int(self.ints[_HEADER + _REC * i + k])

    @property
    def n_modes(self) -> np.ndarray:
        """Modes kept per link ``m_i``, shape (n,) int64."""
        return np.array([self._record(i, 0) for i in range(self.n_links)], np.int64)

    @property
    def offsets(self) -> np.ndarray:
        """Index in ``q`` of ``delta_i1``, shape (n,) int64."""
        return np.array([self._record(i, 1) for i in range(self.n_links)], np.int64)

    def _scalar(self, k: int) -> FloatArray:
        return np.array(
            [self.real[self._record(i, 2) + k] for i in range(self.n_links)]
        )

    @property
    def lengths(self) -> FloatArray:
        """Link lengths ``l_i`` [m], shape (n,)."""
        return self._scalar(_L)

    @property
    def gravity(self) -> float:
        """Acceleration of gravity along -Y0 [m/s^2]."""
        return float(self.real[_GRAVITY])

    @property
    def rotation(self) -> bool:
        """``E_k = R(y_k'(l_k))`` (else MODEL.md §3's ``I + y_k'(l_k) S``)."""
        return bool(self.ints[_FLAGS] & _ROTATION)

    @property
    def foreshortening(self) -> bool:
        """Axial foreshortening ``s_i(x)`` in the link points and joints."""
        return bool(self.ints[_FLAGS] & _FORESHORTENING)

    def _matrix(self, first: int, count: int, val: int) -> FloatArray:
        """The (N, N) matrix of ``count`` non-zeros from the ``first``-th on."""
        out = np.zeros((self.n_q, self.n_q))
        start = int(self.ints[_COO]) + 2 * first
        rc = self.ints[start + np.arange(2 * count)].reshape(count, 2)
        out[rc[:, 0], rc[:, 1]] = self.real[int(self.ints[val]) + np.arange(count)]
        return out

    @property
    def stiffness_matrix(self) -> FloatArray:
        """``K`` [N/m], shape (N, N)."""
        return self._matrix(0, int(self.ints[_NNZ_K]), _KVAL)

    @property
    def damping_matrix(self) -> FloatArray:
        """``D`` [N s/m], shape (N, N)."""
        return self._matrix(int(self.ints[_NNZ_K]), int(self.ints[_NNZ_D]), _DVAL)

    @property
    def stiffness_diag(self) -> FloatArray:
        """Diagonal of ``K`` [N/m], shape (N,); zero on the joint rows."""
        return np.diag(self.stiffness_matrix).copy()

    @property
    def damping_diag(self) -> FloatArray:
        """Diagonal of ``D`` [N s/m], shape (N,); zero on the joint rows."""
        return np.diag(self.damping_matrix).copy()

    def arm_scalars(self) -> tuple[float, float, float]:
        """``(m_p [kg], J_p [kg m^2], gravity [m/s^2])``."""
        return (
            float(self.real[_PAYLOAD_MASS]),
            float(self.real[_PAYLOAD_INERTIA]),
            float(self.real[_GRAVITY]),
        )

    def link_block(self, i: int) -> tuple[float, float, float, float, float]:
        """``(l, rho, m_h, J_h, J_r)`` of link ``i`` (0-based)."""
        b = self._record(i, 2)
        return tuple(float(v) for v in self.real[b : b + _BLOCK_SCALARS])  # type: ignore[return-value]


def link_block(
    modes: LinkModes,
    hub: tuple[float, float, float],
    gram: FloatArray,
    tip_gram: FloatArray | None = None,
    nodes: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = None,
) -> LinkBlock:
    """The :class:`LinkBlock` of a link from its modes and hub.

    ``hub = (m_h [kg], J_h, J_r [kg m^2])``; ``gram`` (m + 2, m + 2) without hub and
    payload; ``tip_gram`` (m, m), zero if omitted; ``nodes = (x, rho w, phi (k, m),
    G (k, m, m))``, none if omitted.
    """
    m = modes.n_modes
    x, w, phi, gr = nodes or (
        np.zeros(0),
        np.zeros(0),
        np.zeros((0, m)),
        np.zeros((0, m, m)),
    )
    return LinkBlock(
        modes.length,
        modes.linear_density,
        *hub,
        modes.tip_value,
        modes.tip_slope,
        modes.base_slope,
        np.zeros((m, m)) if tip_gram is None else tip_gram,
        gram,
        x,
        w,
        phi,
        gr,
    )


def pack_params(
    links: Sequence[LinkBlock],
    payload_mass: float,
    payload_inertia: float,
    gravity: float,
    stiffness: FloatArray,
    damping: FloatArray,
    *,
    rotation: bool = False,
    foreshortening: bool = False,
) -> KernelParams:
    """Pack an arm's data into :class:`KernelParams` (the flat layout of the kernels).

    Parameters
    ----------
    links : sequence of LinkBlock
        The links, base to tip; ``q = [theta_1..theta_n, delta_1, .., delta_n]``.
    payload_mass, payload_inertia, gravity : float
        ``m_p`` [kg] at ``r_(n+1)``, ``J_p`` [kg m^2] on ``alpha_p``, gravity along
        -Y0 [m/s^2].
    stiffness, damping : ndarray, shape (N, N)
        ``K`` [N/m] and ``D`` [N s/m], any pattern (their non-zeros are kept).
    rotation, foreshortening : bool
        The two corrections of the consistent kinematics (both off: MODEL.md §3).
        With ``foreshortening`` the links' nodes are used (and must be given).
    """
    n = len(links)
    counts = [int(lk.tip_value.shape[0]) for lk in links]
    N = n + sum(counts)
    K = np.asarray(stiffness, dtype=float).reshape(N, N)
    D = np.asarray(damping, dtype=float).reshape(N, N)
    real: list[float] = [float(payload_mass), float(payload_inertia), float(gravity)]
    records: list[int] = []
    off = n
    for i, (lk, m) in enumerate(zip(links, counts, strict=True)):
        last = i == n - 1
        G = np.array(lk.gram, dtype=float).reshape(m + 2, m + 2)
        G[0, 0] += lk.hub_mass  # hub i sits at r_i: u = [1, 0, 0..]
        tipu = np.concatenate([[1.0, lk.length], lk.tip_value])
        if last:  # payload at r_(n+1) = p_n(l_n): u = [1, l, phi(l)]
            G += payload_mass * np.outer(tipu, tipu)
        block = [
            lk.length,
            lk.linear_density,
            lk.hub_mass,
            lk.hub_inertia,
            lk.rotor_inertia,
            *lk.tip_value,
            *lk.tip_slope,
            *lk.base_slope,
            *np.asarray(lk.tip_gram, dtype=float).reshape(m * m),
            *G.ravel(),
        ]
        start = len(real)
        real.extend(float(v) for v in block)
        node_start = len(real)
        n_nodes = 0
        if foreshortening:  # the link's nodes, the hub and (last link) the payload
            xs = [0.0, *lk.node_x]
            ws = [lk.hub_mass, *lk.node_weight]
            k = len(lk.node_x)
            phis = [np.zeros(m), *np.asarray(lk.node_phi).reshape(k, m)]
            grams = [np.zeros((m, m)), *np.asarray(lk.node_gram).reshape(k, m, m)]
            if last:
                xs.append(lk.length)
                ws.append(payload_mass)
                phis.append(lk.tip_value)
                grams.append(lk.tip_gram)
            keep = [k for k, w in enumerate(ws) if w != 0.0]
            n_nodes = len(keep)
            # by quantity: x (k,), rho w (k,), phi (k, m), G(x) (k, m, m)
            real.extend(float(xs[k]) for k in keep)
            real.extend(float(ws[k]) for k in keep)
            for part in (phis, grams):
                real.extend(float(v) for k in keep for v in np.ravel(part[k]))
        records += [m, off, start, node_start, n_nodes]
        off += m
    coo: list[int] = []
    vals: list[float] = []
    for A in (K, D):
        rows, cols = np.nonzero(A)
        for r, c in zip(rows, cols, strict=True):
            coo += [int(r), int(c)]
            vals.append(float(A[r, c]))
    flags = (_ROTATION if rotation else 0) | (_FORESHORTENING if foreshortening else 0)
    nnz_k = int(np.count_nonzero(K))
    head = [n, N, flags, nnz_k, len(vals) - nnz_k, 0, 0, 0]
    head[_COO] = _HEADER + len(records)
    head[_KVAL] = len(real)
    head[_DVAL] = len(real) + nnz_k
    index = np.array([*head, *records, *coo], dtype=np.int64)
    return KernelParams(ints=index, real=np.array([*real, *vals], dtype=float))


@numba.njit(cache=True, inline="always")
def _modal_sum(rv, start, x, off, m):
    """``sum_j rv[start + j] x[off + j]`` over a link's ``m`` modes (``y_i(l_i)``)."""
    acc = 0.0
    for j in range(m):
        acc += rv[start + j] * x[off + j]
    return acc


@numba.njit(cache=True, inline="always", fastmath={"reassoc", "contract"})
def _axpy4(y, w_, xr, xi, zr, zi, gr, lo, hi):
    """``y[c] += Re(conj(A_c) x + conj(B_c) z) + gr gphi_c`` for ``lo <= c < hi``.

    ``w_`` is :func:`_assemble`'s workspace (rows ``Ar, Ai, Br, Bi`` and ``gphi``).
    On slices from ``lo``, so that the loop index starts at 0 (no negative-index
    wraparound; the loop vectorises).
    """
    k = hi - lo
    ys = y[lo:hi]
    a_r = w_[0, lo:hi]
    a_i = w_[1, lo:hi]
    b_r = w_[4, lo:hi]
    b_i = w_[5, lo:hi]
    gp = w_[14, lo:hi]
    for t in range(k):
        ys[t] += a_r[t] * xr + a_i[t] * xi + b_r[t] * zr + b_i[t] * zi + gp[t] * gr


#: Length of the workspace of :func:`_assemble` per coordinate.
WORK = 16


@numba.njit(cache=True, fastmath={"reassoc", "contract"})
def _assemble(q, qd, p, M, h, g, want_h, ws):
    """Add ``M`` (N, N; lower triangle only), ``h`` (N,), ``g`` (N,) in place.

    The caller zeroes them and the workspace ``ws`` (``WORK N``,); ``h`` only if
    ``want_h``. Per link, the integrals of the module docstring: closed forms of the
    link's Gram block without foreshortening, node sums with it. The per-column
    complex quantities are kept as real and imaginary rows (``*r``, ``*i``), so that
    the inner loops over columns vectorise; nothing is allocated.
    """
    idx = p.ints
    rv = p.real
    n = idx[_N_LINKS]
    N = idx[_N_Q]
    rot = (idx[_FLAGS] & _ROTATION) != 0
    fs = (idx[_FLAGS] & _FORESHORTENING) != 0
    w_ = ws[: WORK * N].reshape((WORK, N))
    Ar, Ai = w_[0], w_[1]  # A = dr_i/dq
    Lr, Li = w_[2], w_[3]  # L = (dW_i/dq) / W_i
    Br, Bi = w_[4], w_[5]  # B = dW_i/dq
    Pr, Pi = w_[6], w_[7]  # dense columns: m0 A + c1 B; at delta_i: f_j = int dz_j
    Qr, Qi = w_[8], w_[9]  # dense: conj(c1) A + c2 B; at delta_i: int conj(z) dz_j
    Zr, Zi = w_[10], w_[11]  # at delta_i: int conj(dz_j) zeta
    Dr, Di = w_[12], w_[13]  # at delta_i: dz_j(l_i)
    gphi = w_[14]  # dPhi_i/dq
    gv = w_[15]  # at delta_i: (G_i(x) delta_i)_j at a node
    ar = 0j  # bias acceleration of r_i (qdd = 0)
    theta_sum = 0.0
    prod_e = 1.0 + 0j
    om = 0j  # Wdot_i / W_i
    extra = 0j  # d(om)/dt at qdd = 0 beyond om^2 (small-slope E only)
    grav = rv[_GRAVITY]
    for i in range(n):
        rec = _HEADER + _REC * i
        m = idx[rec]
        off = idx[rec + 1]
        blk = idx[rec + 2]
        tv = blk + _BLOCK_SCALARS  # tip_value (m), then tip_slope, base_slope
        ts = tv + m
        bs = ts + m
        tg = bs + m  # tip_gram (m, m)
        gb = tg + m * m  # Gram block (m + 2, m + 2)
        r = m + 2
        theta_sum += q[i]
        Li[i] += 1.0
        om += 1j * qd[i]
        gphi[i] += 1.0
        W = complex(np.cos(theta_sum), np.sin(theta_sum)) * prod_e
        wr, wi = W.real, W.imag
        w2 = wr * wr + wi * wi
        b = W * (om * om + extra)
        om2 = 2.0 * om
        # dense columns of link i (where A and B live): theta_1..theta_i, then
        # delta_1..delta_(i-1): the runs [0, i] and [n, off); delta_i: [off, off + m)
        n_dense = off - n + i + 1
        shift = n - i - 1
        for a in range(n_dense):
            c = a if a <= i else a + shift
            Br[c] = wr * Lr[c] - wi * Li[c]
            Bi[c] = wr * Li[c] + wi * Lr[c]
        # tip of the link: z(l), dz_j(l), zeta(l) = 2 om zdot(l) + zddot(l)
        L = rv[blk + _L]
        yl = 0.0
        ydl = 0.0
        sl = 0.0
        sdl = 0.0
        sddl = 0.0
        for j in range(m):
            gj = 0.0
            gdj = 0.0
            if fs:
                for k in range(m):
                    gj += rv[tg + j * m + k] * q[off + k]
                    gdj += rv[tg + j * m + k] * qd[off + k]
            yl += rv[tv + j] * q[off + j]
            ydl += rv[tv + j] * qd[off + j]
            sl += q[off + j] * gj
            sdl += qd[off + j] * gj
            sddl += qd[off + j] * gdj
            Dr[off + j] = -gj
            Di[off + j] = rv[tv + j]
        zl = complex(L - 0.5 * sl, yl)
        zetal = om2 * complex(-sdl, ydl) - sddl
        if not fs:  # z = x + i y, linear in delta: closed forms of the Gram block
            m0 = rv[gb]
            c1 = complex(rv[gb + 1], 0.0)
            c2 = rv[gb + r + 1]
            Z0 = 0j
            Z1 = 0j
            for j in range(m):
                dj = q[off + j]
                ddj = qd[off + j]
                g0j = rv[gb + 2 + j]
                g1j = rv[gb + r + 2 + j]
                row = gb + (2 + j) * r + 2
                phd = 0.0  # (Phi delta)_j
                phdd = 0.0  # (Phi delta_dot)_j
                for k in range(m):
                    phd += rv[row + k] * q[off + k]
                    phdd += rv[row + k] * qd[off + k]
                for k in range(j + 1):  # row j of the lower triangle
                    M[off + j, off + k] += w2 * rv[row + k]
                c1 += 1j * g0j * dj
                c2 += dj * phd
                Pr[off + j] = 0.0
                Pi[off + j] = g0j
                Qr[off + j] = phd
                Qi[off + j] = g1j
                Z0 += om2 * complex(0.0, g0j * ddj)
                Z1 += om2 * complex(dj * phdd, g1j * ddj)
                zj = om2 * phdd
                Zr[off + j] = zj.real
                Zi[off + j] = zj.imag
        else:  # node sums over the link (its hub and payload are nodes too)
            m0 = 0.0
            c1 = 0j
            c2 = 0.0
            Z0 = 0j
            Z1 = 0j
            for j in range(m):
                Pr[off + j] = 0.0
                Pi[off + j] = 0.0
                Qr[off + j] = 0.0
                Qi[off + j] = 0.0
                Zr[off + j] = 0.0
                Zi[off + j] = 0.0
            # the link's nodes as views (from 0: no negative-index wraparound)
            cnt = idx[rec + 4]
            n0 = idx[rec + 3]
            xn = rv[n0 : n0 + cnt]
            wn = rv[n0 + cnt : n0 + 2 * cnt]
            phn = rv[n0 + 2 * cnt : n0 + (2 + m) * cnt].reshape((cnt, m))
            Gn3 = rv[n0 + (2 + m) * cnt : n0 + (2 + m + m * m) * cnt].reshape(
                (cnt, m, m)
            )
            qo = q[off : off + m]
            qdo = qd[off : off + m]
            gvo = gv[off : off + m]
            Md = M[off : off + m, off : off + m]
            for gi in range(cnt):
                w = wn[gi]
                y = 0.0
                yd = 0.0
                s = 0.0
                sd = 0.0
                sdd = 0.0
                for j in range(m):
                    gj = 0.0
                    gdj = 0.0
                    for k in range(m):
                        gj += Gn3[gi, j, k] * qo[k]
                        gdj += Gn3[gi, j, k] * qdo[k]
                    gvo[j] = gj
                    y += phn[gi, j] * qo[j]
                    yd += phn[gi, j] * qdo[j]
                    s += qo[j] * gj
                    sd += qdo[j] * gj
                    sdd += qdo[j] * gdj
                zr = xn[gi] - 0.5 * s
                wz = w * complex(zr, -y)  # w conj(z)
                m0 += w
                c1 += w * complex(zr, y)
                c2 += w * (zr * zr + y * y)
                zeta = om2 * complex(-sd, yd) - sdd
                if want_h:
                    Z0 += w * zeta
                    Z1 += wz * zeta
                ww = w2 * w
                for j in range(m):
                    phj = phn[gi, j]
                    gj = gvo[j]
                    dzj = complex(-gj, phj)
                    fj = w * dzj
                    gamj = wz * dzj
                    Pr[off + j] += fj.real
                    Pi[off + j] += fj.imag
                    Qr[off + j] += gamj.real
                    Qi[off + j] += gamj.imag
                    if want_h:
                        zj = fj.conjugate() * zeta
                        Zr[off + j] += zj.real
                        Zi[off + j] += zj.imag
                    for k in range(j + 1):  # w2 int Re(conj(dz_j) dz_k)
                        Md[j, k] += ww * (phj * phn[gi, k] + gj * gvo[k])
        # dense block:
        # Re(conj(A_a) (m0 A_b + c1 B_b) + conj(B_a) (conj(c1) A_b + c2 B_b))
        jh = rv[blk + _HUB_INERTIA]
        jr = rv[blk + _ROTOR_INERTIA]
        c1r, c1i = c1.real, c1.imag
        for a in range(n_dense):
            c = a if a <= i else a + shift
            Pr[c] = m0 * Ar[c] + c1r * Br[c] - c1i * Bi[c]
            Pi[c] = m0 * Ai[c] + c1r * Bi[c] + c1i * Br[c]
            Qr[c] = c1r * Ar[c] + c1i * Ai[c] + c2 * Br[c]
            Qi[c] = c1r * Ai[c] - c1i * Ar[c] + c2 * Bi[c]
        # row cb of the lower triangle, columns ca <= cb (both dense)
        for a in range(n_dense):
            cb = a if a <= i else a + shift
            xr, xi, yr, yi = Pr[cb], Pi[cb], Qr[cb], Qi[cb]
            gr = (jh + jr) * gphi[cb]
            Mrow = M[cb]
            _axpy4(Mrow, w_, xr, xi, yr, yi, gr, 0, min(cb, i) + 1)
            if cb >= n:
                _axpy4(Mrow, w_, xr, xi, yr, yi, gr, n, cb + 1)
        if jh != 0.0:  # alpha_i0 = Phi_i + y_i'(0) also turns with delta_i
            for j in range(m):
                bj = jh * rv[bs + j]
                Mrow = M[off + j]
                for ca in range(i + 1):
                    Mrow[ca] += bj * gphi[ca]
                for ca in range(n, off):
                    Mrow[ca] += bj * gphi[ca]
                for k in range(j + 1):
                    Mrow[off + k] += bj * rv[bs + k]
        # cross block Re(conj(A_a) W f_j + conj(B_a) W gam_j)
        for j in range(m):
            cj = off + j
            f0 = W * complex(Pr[cj], Pi[cj])
            f1 = W * complex(Qr[cj], Qi[cj])
            f0r, f0i, f1r, f1i = f0.real, f0.imag, f1.real, f1.imag
            _axpy4(M[cj], w_, f0r, f0i, f1r, f1i, 0.0, 0, i + 1)
            _axpy4(M[cj], w_, f0r, f0i, f1r, f1i, 0.0, n, off)
        if want_h:
            ia0 = m0 * ar + b * c1 + W * Z0  # int a
            ia1 = c1.conjugate() * ar + b * c2 + W * Z1  # int conj(z) a
            i0r, i0i, i1r, i1i = ia0.real, ia0.imag, ia1.real, ia1.imag
            _axpy4(h, w_, i0r, i0i, i1r, i1i, 0.0, 0, i + 1)
            _axpy4(h, w_, i0r, i0i, i1r, i1i, 0.0, n, off)
            Wc = W.conjugate()
            for j in range(m):
                cj = off + j
                iaj = (
                    complex(Pr[cj], -Pi[cj]) * ar
                    + b * complex(Qr[cj], -Qi[cj])
                    + W * complex(Zr[cj], Zi[cj])
                )
                h[cj] += (Wc * iaj).real
        if grav != 0.0:
            for a in range(n_dense):
                ca = a if a <= i else a + shift
                g[ca] += grav * Pi[ca]
            for j in range(m):
                g[off + j] += grav * (wr * Pi[off + j] + wi * Pr[off + j])
        # frame of link i+1: r_(i+1) = p_i(l_i)
        zlr, zli = zl.real, zl.imag
        for a in range(n_dense):
            ca = a if a <= i else a + shift
            Ar[ca] += zlr * Br[ca] - zli * Bi[ca]
            Ai[ca] += zlr * Bi[ca] + zli * Br[ca]
        for j in range(m):
            Ar[off + j] = wr * Dr[off + j] - wi * Di[off + j]
            Ai[off + j] = wr * Di[off + j] + wi * Dr[off + j]
        if want_h:
            ar = ar + b * zl + W * zetal
        e = _modal_sum(rv, ts, q, off, m)  # e_i = y_i'(l_i) and its rate
        ed = _modal_sum(rv, ts, qd, off, m)
        if rot:
            E = complex(np.cos(e), np.sin(e))
            for j in range(m):
                Li[off + j] += rv[ts + j]
            om += 1j * ed
        else:
            E = complex(1.0, e)
            inv_e = complex(1.0, -e) / (1.0 + e * e)  # 1 / E
            ie = 1j * inv_e
            for j in range(m):
                Lr[off + j] += rv[ts + j] * ie.real
                Li[off + j] += rv[ts + j] * ie.imag
            om += ed * ie
            extra += ed * ed * inv_e * inv_e
        for j in range(m):
            gphi[off + j] += rv[ts + j]
        prod_e *= E
    # payload inertia on alpha_p = Phi_n + y_n'(l_n) (gphi now includes e_n)
    jp = rv[_PAYLOAD_INERTIA]
    if jp != 0.0:
        for a in range(N):
            ga = jp * gphi[a]
            for bb in range(a + 1):
                M[a, bb] += ga * gphi[bb]


@numba.njit(cache=True)
def _mirror(M):
    """Copy the lower triangle of ``M`` (N, N) into the upper one, in place."""
    N = M.shape[0]
    for a in range(N):
        for bb in range(a + 1, N):
            M[a, bb] = M[bb, a]


@numba.njit(cache=True, fastmath={"reassoc", "contract"})
def _applied_forces_into(q, qd, u, h, g, p, rhs):
    """``rhs = Q u - h - D qd - K q - g`` (N,): the right side of ``M qdd = ...``.

    ``u`` (n,) acts on the joint angles, the first ``n`` coordinates (shorter: on the
    first ``len(u)``); ``K`` and ``D`` are any matrices (their non-zeros in ``p``).
    """
    idx = p.ints
    rv = p.real
    N = q.shape[0]
    for k in range(N):
        rhs[k] = -h[k] - g[k]
    for k in range(u.shape[0]):
        rhs[k] += u[k]
    nk = idx[_NNZ_K]
    coo = idx[_COO]
    kv = idx[_KVAL]
    for e in range(nk):
        rhs[idx[coo + 2 * e]] -= rv[kv + e] * q[idx[coo + 2 * e + 1]]
    coo += 2 * nk
    dv = idx[_DVAL]
    for e in range(idx[_NNZ_D]):
        rhs[idx[coo + 2 * e]] -= rv[dv + e] * qd[idx[coo + 2 * e + 1]]


@numba.njit(cache=True)
def _applied_forces(q, qd, u, h, g, params):
    """:func:`_applied_forces_into`, into a new array (N,)."""
    rhs = np.empty(q.shape[0])
    _applied_forces_into(q, qd, u, h, g, params, rhs)
    return rhs


@numba.njit(cache=True, fastmath={"reassoc", "contract"})
def _solve_free_into(M, b, free, out):
    """``out = qdd`` with ``M_ff qdd_f = b_f`` and ``qdd = 0`` on held coordinates.

    Held coordinates (``free[k]`` False) are constraints: their rows and columns
    leave the system. Only the lower triangle of ``M`` (N, N, C-contiguous) is read.
    The free rows and columns are gathered in place into the leading ``nf x nf``
    block of ``M``'s buffer and factorised there, ``M_ff = L L^T`` (Cholesky by dot
    products along rows, the reciprocal of ``L_jj`` kept on the diagonal); ``M`` and
    ``b`` are overwritten, nothing is allocated. All NaN if ``M_ff`` is not positive
    definite.
    """
    N = b.shape[0]
    F = M.reshape(N * N)
    nf = 0
    for k in range(N):
        if free[k]:
            b[nf] = b[k]
            nf += 1
    if nf < N:
        # entry (s, t), t <= s, goes to s nf + t <= r N + c, its source; sources are
        # read in increasing order, so none is overwritten before it is read
        s = 0
        for r in range(N):
            if free[r]:
                t = 0
                for c in range(r + 1):
                    if free[c]:
                        F[s * nf + t] = F[r * N + c]
                        t += 1
                s += 1
    A = F[: nf * nf].reshape((nf, nf))  # 2-D: indices numba knows are >= 0
    for j in range(nf):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            for k in range(N):
                out[k] = np.nan
            return
        inv = 1.0 / np.sqrt(d)
        A[j, j] = inv
        for i in range(j + 1, nf):
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v * inv
    for i in range(nf):  # L y = b
        v = b[i]
        for k in range(i):
            v -= A[i, k] * b[k]
        b[i] = v * A[i, i]
    for i in range(nf - 1, -1, -1):  # L^T x = y, by columns of L^T (rows of L)
        x = b[i] * A[i, i]
        b[i] = x
        for k in range(i):
            b[k] -= A[i, k] * x
    s = nf - 1
    for k in range(N - 1, -1, -1):
        if free[k]:
            out[k] = b[s]
            s -= 1
        else:
            out[k] = 0.0


@numba.njit(cache=True)
def _solve_free(M, rhs, free):
    """:func:`_solve_free_into`, into a new array (N,); ``M``, ``rhs`` overwritten."""
    out = np.empty(rhs.shape[0])
    _solve_free_into(M, rhs, free, out)
    return out
