"""The modal integrator: DOP853 on the arm's linear modes, propagated exactly.

An arm with held shafts is a near-linear oscillator: about the undeformed
configuration ``q*`` its free coordinates obey ``M0 qdd + D0 qd + K0 q = r(q, qd)``
with ``M0 = M(q*)`` and ``K0``, ``D0`` on the free coordinates (MODEL.md §4), and
the remainder ``r`` is of second order in the deflections. An explicit method must
resolve every mode (to 56 Hz on the held Table 1 arm) to the tolerance for the whole
run. Here the linear part is propagated exactly instead (a Lawson, or
integrating-factor, method; Hochbruck & Ostermann, *Exponential integrators*, Acta
Numerica 19, 2010, sec. 2.7). In the modes ``q = q* + Phi eta`` of
``K0 Phi = M0 Phi Omega^2`` the linear part is ``x' = L x``, ``x = [eta, eta']``,
``L = [[0, I], [-Omega^2, -C]]``, ``C = Phi^-1 M0^-1 D0 Phi``; in the coordinates
``z = W^-1 x`` of its real eigenvector pairs it falls into 2 x 2 blocks ``sig I +
A0`` (``A0^2 = -r^2 I``: the mode's frequency ``r``, its decay ``sig``) or pairs of
real eigenvalues, whose exact flow is ``R(t) D(t)``, a rotation
``R = cos(r t) I + sin(r t) / r A0`` and a decay ``D = exp(sig t)``. Without
damping (or when the eigenvectors of ``L`` are ill-conditioned or defective: a free
shaft, a critically damped mode) ``C`` is left out of ``L`` and ``z`` is
``(eta_j, eta_j')``. The variables ``v = D(t_n - t) R(-t) z``, the rotation taken
from ``t = 0`` and the decay from the start ``t_n`` of the current step (so that it
never overflows: the frame moves at every step, ``dop853._frame_step``), obey

    v' = D(t_n - t) R(-t) psi(z, t),   psi = W^-1 [eta', Phi^-1 qdd] - B z,

``B`` the blocks' linear part, with ``qdd`` the full forward dynamics (every
nonlinearity, the off-linear damping, gravity and the torque are in ``psi``: the
equations are the same, only the split differs). ``v`` varies as slowly as ``psi``
is small. DOP853 (:mod:`flexarm.simulation.dop853`, its step control and dense
output unchanged, the error measured on ``v`` in the step's frame) integrates
``v``; the samples are mapped back exactly. A mode of zero frequency without damping
(a free shaft without a spring) is left unsplit (``eta' = eta'``, ``eta'' = psi``).

The columns of ``Phi`` are scaled to a largest entry of 1 and the eigenvectors of
``L`` to a largest ``eta`` entry of 1, so ``z`` carries the unit of the coordinate it
moves most (m or rad) and ``rtol``, ``atol`` mean what they mean for the other
integrators.

When it pays (measured, ``benchmarks/work_precision.py``, docs/simulation.md): held
shafts, undamped — the Table 1 arm held, 10 s at rtol 1e-8: 52 547 evaluations and
an error of 3e-11 against a rtol-1e-12 reference, against 78 167 and 8e-10 for
DOP853; and with the paper's damping at tight tolerances — 10 s at rtol 1e-9:
10 676 evaluations (error 1.4e-12) against Radau's 20 512 (4e-12). With free
massless shafts the remainder is large (a fifth of the linear forces: the arm swings
as a mechanism) and it gains nothing;
:func:`~flexarm.simulation.method.choose_method` says when ``"auto"`` takes it.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from typing import Any

import numpy as np

from flexarm._aot import Entry
from flexarm._typing import ArrayLike, FloatArray
from flexarm.simulation import _arm_rhs
from flexarm.simulation._arm_rhs import _torque_into
from flexarm.simulation._base import IntegrationResult, SampleGrid

__all__ = [
    "ModalBasis",
    "ModalIntegrator",
    "modal_basis",
    "modal_data",
    "modal_integrator",
]

#: Largest condition number of the eigenvectors of the damped linearisation for
#: which the damping goes into the flow (:func:`_damped_blocks`): the Table 1 arm
#: held, paper damping: 1.7e3; the 5 x 5 chain: 7e5, where errors in ``z`` grew
#: into the coordinates (1e-6 at rtol 1e-8, measured) and Radau is the method.
_MAX_COND = 1e4


# ---------------------------------------------------------------- compiled parts
def _rotation(s2, t):  # pragma: no cover - compiled
    """``(C, S)`` of the rotation ``C I + S A0`` of a kind-0 block at ``t`` [s]:
    ``C = cos(r t)``, ``S = sin(r t) / r``, ``r^2 = s2 > 0`` (``1, 0`` at ``s2 = 0``:
    no rotation)."""
    if s2 > 0.0:
        r = math.sqrt(s2)
        return math.cos(r * t), math.sin(r * t) / r
    return 1.0, 0.0


def _decay(kind, sig, s2, tau, z):  # pragma: no cover - compiled
    """``z <- D(tau) z`` (2 nb,): the decay of every block over ``tau`` [s].

    ``exp(sig tau)`` on both entries of a kind-0 block, ``exp(sig tau)``,
    ``exp(s2 tau)`` on those of a kind-1 block (two real eigenvalues).
    """
    for k in range(kind.shape[0]):
        if kind[k] == 1:
            z[2 * k] *= math.exp(sig[k] * tau)
            z[2 * k + 1] *= math.exp(s2[k] * tau)
        elif sig[k] != 0.0:
            d = math.exp(sig[k] * tau)
            z[2 * k] *= d
            z[2 * k + 1] *= d


def modal_rhs(t, v, seg, data, out):  # pragma: no cover - compiled
    """``dv/dt`` (2 nf,) of the modal variables ``v`` into ``out`` (module docstring).

    ``data = (params, free, start, value, slope, u, work, q_ref, idx, P, Q, U, V,
    kind, sig, s2, a0, base)``: those of the arm's right-hand side
    (``_arm_rhs.arm_rhs``), the run's scratch arrays ``work = (q, qd, qdd, z, nl,
    rot)`` ((N,) x 3, (2 nf,) x 3: no allocation per call), then the basis
    (:class:`ModalBasis`: ``q_f = q_ref_f + P z``, ``qd_f = Q z``, ``z' = U qd_f +
    V qdd_f``, the blocks of the linear flow) and ``base`` (1,), the start [s] of
    the current step: ``z = R(t) D(t - base) v``. Undamped modes come in the compact
    form of :meth:`ModalBasis.arrays`.
    """
    params, free, start, value, slope, u, work = data[:7]
    q_ref, idx, P, Q, U, V, kind, sig, s2, a0, base = data[7:]
    q, qd, qdd, z, nl, rot = work  # rot: C, S of each block's rotation at t
    N = q_ref.shape[0]
    nf = idx.shape[0]
    nz = 2 * nf
    _torque_into(t, seg, start, value, slope, u)
    compact = P.shape[1] == nf  # the undamped modes: z = (eta_j, eta_j'), no decay
    for i in range(nz):
        z[i] = v[i]
    if not compact:
        _decay(kind, sig, s2, t - base[0], z)
    for k in range(kind.shape[0]):  # z = R(t) D v
        if kind[k] == 0:
            c, sn = _rotation(s2[k], t)
            rot[2 * k] = c
            rot[2 * k + 1] = sn
            a = z[2 * k]
            b = z[2 * k + 1]
            z[2 * k] = (c + sn * a0[k, 0]) * a + sn * a0[k, 1] * b
            z[2 * k + 1] = sn * a0[k, 2] * a + (c + sn * a0[k, 3]) * b
    for k in range(N):
        q[k] = q_ref[k]
        qd[k] = 0.0
    for r in range(nf):
        acc = 0.0
        accd = 0.0
        if compact:  # q_f = q_ref_f + Phi eta, qd_f = Phi eta' (P = Phi)
            for j in range(nf):
                acc += P[r, j] * z[2 * j]
                accd += P[r, j] * z[2 * j + 1]
        else:
            for j in range(nz):
                acc += P[r, j] * z[j]
                accd += Q[r, j] * z[j]
        k = idx[r]
        q[k] += acc
        qd[k] = accd
    forward_dynamics_into(q, qd, u, free, params, qdd)
    if compact:  # z' = (eta_j', (Phi^-1 qdd_f)_j) (V = Phi^-1)
        for j in range(nf):
            acc = 0.0
            for r in range(nf):
                acc += V[j, r] * qdd[idx[r]]
            nl[2 * j] = z[2 * j + 1]
            nl[2 * j + 1] = acc
    else:
        for i in range(nz):  # z' = U qd_f + V qdd_f
            acc = 0.0
            for r in range(nf):
                acc += U[i, r] * qd[idx[r]] + V[i, r] * qdd[idx[r]]
            nl[i] = acc
    for k in range(kind.shape[0]):  # psi = z' - B z, then R(-t): dv = D^-1 R(-t) psi
        a = z[2 * k]
        b = z[2 * k + 1]
        if kind[k] == 1:
            out[2 * k] = nl[2 * k] - sig[k] * a
            out[2 * k + 1] = nl[2 * k + 1] - s2[k] * b
        else:
            ra = nl[2 * k] - (sig[k] + a0[k, 0]) * a - a0[k, 1] * b
            rb = nl[2 * k + 1] - a0[k, 2] * a - (sig[k] + a0[k, 3]) * b
            c = rot[2 * k]
            sn = rot[2 * k + 1]
            out[2 * k] = (c - sn * a0[k, 0]) * ra - sn * a0[k, 1] * rb
            out[2 * k + 1] = -sn * a0[k, 2] * ra + (c - sn * a0[k, 3]) * rb
    if not compact:
        _decay(kind, sig, s2, base[0] - t, out)


def modal_frame_step(t_new, h, y_new, f_new, data):  # pragma: no cover - compiled
    """The next step's frame (``dop853._frame_step``): ``y_new``, ``f_new`` of the
    step ``h`` [s] decayed by ``D(h)``, the frame's base moved to ``t_new``."""
    kind, sig, s2 = data[-5:-2]
    _decay(kind, sig, s2, h, y_new)
    _decay(kind, sig, s2, h, f_new)
    data[-1][0] = t_new


def modal_frame_end(h, y_end, data):  # pragma: no cover - compiled
    """``y_end`` of a step ``h`` [s] decayed by ``D(h)`` (``dop853._frame_end``)."""
    kind, sig, s2 = data[-5:-2]
    _decay(kind, sig, s2, h, y_end)


def modal_frame_sample(out, i, tau, data):  # pragma: no cover - compiled
    """A dense sample out of its step's frame (``dop853._frame_sample``):
    ``out[i] <- D(tau) out[i]``, ``tau`` [s] past the step's start."""
    kind, sig, s2 = data[-5:-2]
    _decay(kind, sig, s2, tau, out[i])


def forward_dynamics_into(q, qd, u, free, params, out):  # pragma: no cover
    raise NotImplementedError  # placeholder, bound to the kernel per compile


@cache
def _compiled() -> tuple[Any, tuple[Any, ...], tuple[str, ...]]:
    """The jitted, disk-cached :func:`modal_rhs`, the frame hooks and the files
    they depend on."""
    import numba

    from flexarm.dynamics import _entry
    from flexarm.simulation._jit import _fingerprint, clone

    deps = tuple(dict.fromkeys((*_entry.SOURCES, _arm_rhs.__file__, __file__)))
    glb = dict(globals())
    glb["forward_dynamics_into"] = _entry.forward_dynamics_into

    def jit(fn: Any) -> Any:
        name = f"entry_{_fingerprint(fn, deps)}"
        glb[fn.__name__] = numba.njit(cache=True, inline="always")(clone(fn, glb, name))
        return glb[fn.__name__]

    jit(_rotation)
    jit(_decay)
    jit(_torque_into)
    # inlined into the integrator's stages: the packed parameters are unpacked
    # once per step routine, not taken and released per evaluation
    rhs = jit(modal_rhs)
    hooks = (modal_frame_step, modal_frame_end, modal_frame_sample)
    return rhs, tuple(jit(f) for f in hooks), deps


# ---------------------------------------------------------------- the basis
@dataclasses.dataclass(frozen=True, eq=False)
class ModalBasis:
    """The linear modes the modal integrator propagates exactly.

    The modal state ``z`` (2 nf,) is a pair of entries per block of the linear flow
    ``E(tau)`` (:func:`_block_terms`): an undamped mode (``eta_j``, ``eta_j'``; a
    mode of zero frequency drifts exactly, ``S = tau``), or with damping in the
    flow (``damped``) a complex pair of eigenvalues of the linearisation (the real
    and imaginary parts of its eigenvector) or two real ones.

    Attributes
    ----------
    q_ref : ndarray, shape (N,)
        Configuration linearised about [rad, m]: the initial joint angles, every
        modal coordinate zero (the undeformed arm).
    idx : ndarray of int64, shape (nf,)
        The free coordinates.
    phi : ndarray, shape (nf, nf)
        Undamped mode shapes (columns, largest entry 1) on the free coordinates.
    phi_inv : ndarray, shape (nf, nf)
        Their inverse.
    omega : ndarray, shape (nf,)
        Undamped frequencies [rad/s], ascending (0 for a mode without stiffness).
    W, W_inv : ndarray, shape (2 nf, 2 nf)
        ``[eta, eta'] = W z`` (and back).
    P, Q : ndarray, shape (nf, 2 nf)
        ``q_f - q_ref_f = P z`` [rad, m], ``qd_f = Q z``.
    U, V : ndarray, shape (2 nf, nf)
        ``z' = U qd_f + V qdd_f``.
    kind, sig, s2, a0 : ndarray, shapes (nf,), (nf,), (nf,), (nf, 4)
        The blocks of the flow (:func:`_block_terms`): ``A0`` row by row; the
        linear part of block k is ``sig I + A0`` (kind 0), ``diag(sig, s2)``
        (kind 1) [1/s].
    damped : bool
        The damping of the linearisation is in the flow.
    """

    q_ref: FloatArray
    idx: np.ndarray
    phi: FloatArray
    phi_inv: FloatArray
    omega: FloatArray
    W: FloatArray
    W_inv: FloatArray
    kind: np.ndarray
    sig: FloatArray
    s2: FloatArray
    a0: FloatArray
    damped: bool = False

    @property
    def P(self) -> FloatArray:
        """``q_f - q_ref_f = P z`` (nf, 2 nf)."""
        return np.ascontiguousarray(self.phi @ self.W[: self.idx.size])

    @property
    def Q(self) -> FloatArray:
        """``qd_f = Q z`` (nf, 2 nf)."""
        return np.ascontiguousarray(self.phi @ self.W[self.idx.size :])

    @property
    def U(self) -> FloatArray:
        """``z' = U qd_f + V qdd_f``: ``U`` (2 nf, nf)."""
        return np.ascontiguousarray(self.W_inv[:, : self.idx.size] @ self.phi_inv)

    @property
    def V(self) -> FloatArray:
        """``V`` (2 nf, nf) of ``z' = U qd_f + V qdd_f``."""
        return np.ascontiguousarray(self.W_inv[:, self.idx.size :] @ self.phi_inv)

    def arrays(self) -> tuple[Any, ...]:
        """``(q_ref, idx, P, Q, U, V, kind, sig, s2, a0)`` of the compiled parts.

        Undamped modes in the compact form the right-hand side recognises by
        ``P.shape[1] == nf``: ``P = Phi``, ``V = Phi^-1`` (nf, nf), ``Q``, ``U``
        empty (the zeros of the full matrices are not multiplied).
        """
        if self.damped:
            mats = (self.P, self.Q, self.U, self.V)
        else:
            nf = self.idx.size
            empty = np.zeros((nf, 0))
            mats = (self.phi, empty, empty, self.phi_inv)
        return (
            self.q_ref, self.idx, *mats, self.kind, self.sig, self.s2,
            np.ascontiguousarray(self.a0),
        )  # fmt: skip

    def to_modal(self, t: float, y: FloatArray) -> FloatArray:
        """The modal variables ``v = R(-t) z`` (2 nf,) of the state ``y = [q, qd]``
        at ``t`` [s], in the frame of a step that starts at ``t``."""
        N = self.q_ref.size
        x = np.concatenate(
            [
                self.phi_inv @ (y[:N][self.idx] - self.q_ref[self.idx]),
                self.phi_inv @ y[N:][self.idx],
            ]
        )
        return self._rotate(np.array([-float(t)]), (self.W_inv @ x)[None])[0]

    def to_state(self, t: ArrayLike, v: FloatArray) -> FloatArray:
        """The states ``[q, qd]`` (n_t, 2 N) of modal variables ``v`` (n_t, 2 nf) at
        ``t`` (n_t,) [s], each in the frame of a step that starts there (the
        integrator's samples, :func:`modal_frame_sample`)."""
        tt = np.asarray(t, dtype=float).reshape(-1)
        N = self.q_ref.size
        if tt.shape[0] == 0:  # a streamed run keeps no samples of its own
            return np.zeros((0, 2 * N))
        z = self._rotate(tt, np.asarray(v, dtype=float).reshape(tt.shape[0], -1))
        y = np.zeros((tt.shape[0], 2 * N))
        y[:, :N] = self.q_ref
        y[:, self.idx] += z @ self.P.T
        y[:, N + self.idx] = z @ self.Q.T
        return y

    def _rotate(self, t: FloatArray, v: FloatArray) -> FloatArray:
        """``R(t) v`` row by row: ``t`` (n_t,) [s], ``v`` (n_t, 2 nb)."""
        r = np.sqrt(np.where(self.kind == 0, self.s2, 0.0))
        rt = np.outer(t, r)
        c = np.cos(rt)
        sn = np.where(r > 0.0, np.sin(rt) / np.where(r > 0.0, r, 1.0), 0.0)
        a, b = v[:, 0::2], v[:, 1::2]
        out = np.empty_like(v)
        out[:, 0::2] = (c + sn * self.a0[:, 0]) * a + sn * self.a0[:, 1] * b
        out[:, 1::2] = sn * self.a0[:, 2] * a + (c + sn * self.a0[:, 3]) * b
        return out


def _undamped_blocks(omega: FloatArray) -> tuple[FloatArray, ...]:
    """``(W, kind, sig, s2, a0)`` of the undamped modes: ``z = (eta_j, eta_j')``."""
    nf = omega.size
    W = np.zeros((2 * nf, 2 * nf))
    W[np.arange(nf), 2 * np.arange(nf)] = 1.0
    W[nf + np.arange(nf), 2 * np.arange(nf) + 1] = 1.0
    a0 = np.zeros((nf, 4))
    a0[:, 1] = omega > 0.0  # a mode of zero frequency: no linear part (unsplit)
    a0[:, 2] = -(omega**2)
    return W, np.zeros(nf, np.int64), np.zeros(nf), omega**2, a0


def _damped_blocks(omega: FloatArray, C: FloatArray) -> tuple[FloatArray, ...] | None:
    """``(W, kind, sig, s2, a0)`` of the eigenvalues of ``[[0, I], [-Omega^2, -C]]``.

    Per complex pair ``sig +- i r`` the real and imaginary parts ``u, w`` of the
    eigenvector (its largest ``eta`` entry scaled to 1): ``L [u, w] = [u, w] (sig I
    + A0)``, ``A0 = [[0, r], [-r, 0]]``; real eigenvalues in pairs (kind 1). None
    when the eigenvectors are (near) dependent (a defective linearisation: a
    critically damped mode, a free shaft), and the damping then stays in ``psi``.
    """
    nf = omega.size
    L = np.zeros((2 * nf, 2 * nf))
    L[:nf, nf:] = np.eye(nf)
    L[nf:, :nf] = -np.diag(omega**2)
    L[nf:, nf:] = -C
    lam, vec = np.linalg.eig(L)
    if not np.all(np.isfinite(lam)):
        return None
    vec = vec / vec[np.argmax(np.abs(vec[:nf]), axis=0), np.arange(2 * nf)]
    scale = np.max(np.abs(lam))
    real = np.abs(lam.imag) <= 1e-12 * scale
    cols, kind, sig, s2, a0 = [], [], [], [], []
    for k in np.flatnonzero(~real & (lam.imag > 0.0)):
        cols += [vec[:, k].real, vec[:, k].imag]
        kind.append(0)
        sig.append(lam[k].real)
        s2.append(lam[k].imag ** 2)
        a0.append([0.0, lam[k].imag, -lam[k].imag, 0.0])
    reals = np.flatnonzero(real)[np.argsort(lam[real].real)]
    if reals.size % 2 or 2 * len(kind) + reals.size != 2 * nf:
        return None
    for a, b in zip(reals[::2], reals[1::2], strict=True):
        cols += [vec[:, a].real, vec[:, b].real]
        kind.append(1)
        sig.append(lam[a].real)
        s2.append(lam[b].real)
        a0.append([0.0, 0.0, 0.0, 0.0])
    W = np.array(cols).T
    if np.linalg.cond(W) > _MAX_COND:
        return None
    return (
        W, np.array(kind, np.int64), np.array(sig), np.array(s2), np.array(a0)
    )  # fmt: skip


def modal_basis(
    params: Any,
    free: np.ndarray,
    q0: FloatArray,
    n_links: int,
    *,
    damped: bool = True,
) -> ModalBasis:
    """The modes of ``K0 Phi = M0 Phi Omega^2`` on the free coordinates, and the flow.

    ``M0 = M(q*)``, ``K0 = K`` on the free coordinates, ``q*`` = ``q0`` with every
    modal coordinate set to zero (the first ``n_links`` entries are joint angles).
    With ``damped`` and a damping ``D0`` on the free coordinates, the flow is that
    of the whole linearisation (``C = Phi^-1 M0^-1 D0 Phi``, :func:`_damped_blocks`)
    where its eigenvectors are independent; else that of the undamped modes.
    A mass matrix that is not positive definite or finite gives the trivial basis
    (identity, zero frequencies: the plain equations), so that the run itself
    reports the failure.
    """
    free = np.asarray(free, dtype=bool)
    idx = np.flatnonzero(free).astype(np.int64)
    nf = idx.size
    q_ref = np.array(q0, dtype=float)
    q_ref[n_links:] = 0.0
    M0 = _arm_rhs.energy_mass_matrix(q_ref, params, rows=idx)
    # K and D are diagonal (MODEL.md §4; assemble_model refuses a full modal K)
    K0 = np.diag(np.asarray(params.stiffness_diag, dtype=float)[idx])
    D0 = np.diag(np.asarray(params.damping_diag, dtype=float)[idx])

    def basis(
        phi: FloatArray, phi_inv: FloatArray, omega: FloatArray, linear: bool = True
    ) -> ModalBasis:
        # linear: M0, D0 are those of a valid linearisation (C may enter the flow)
        blocks = _undamped_blocks(omega)
        damp = False
        if damped and linear and np.all(np.isfinite(D0)):
            C = phi_inv @ np.linalg.solve(M0, D0) @ phi
            if np.any(C != 0.0):
                with np.errstate(all="ignore"):
                    found = _damped_blocks(omega, C)
                if found is not None:
                    blocks, damp = found, True
        W, kind, sig, s2, a0 = (np.ascontiguousarray(b) for b in blocks)
        return ModalBasis(
            q_ref, idx, np.ascontiguousarray(phi), np.ascontiguousarray(phi_inv),
            np.ascontiguousarray(omega), W, np.ascontiguousarray(np.linalg.inv(W)),
            kind, sig, s2, a0, damp,
        )  # fmt: skip

    def trivial() -> ModalBasis:
        return basis(np.eye(nf), np.eye(nf), np.zeros(nf), linear=False)

    if not (np.all(np.isfinite(M0)) and np.all(np.isfinite(K0))):
        return trivial()
    try:
        L = np.linalg.cholesky(M0)
    except np.linalg.LinAlgError:
        return trivial()
    Li = np.linalg.inv(L)
    w2, V = np.linalg.eigh(Li @ K0 @ Li.T)
    phi = Li.T @ V
    phi /= phi[np.argmax(np.abs(phi), axis=0), np.arange(nf)]  # largest entry 1
    try:
        phi_inv = np.linalg.inv(phi)
    except np.linalg.LinAlgError:
        return trivial()
    omega = np.sqrt(np.clip(w2, 0.0, None))
    omega[omega < 1e-9 * max(1.0, float(omega.max(initial=0.0)))] = 0.0
    return basis(phi, phi_inv, omega)


class ModalIntegrator:
    """DOP853 on the modal variables of the arm (module docstring).

    ``run`` takes the arguments and the ``data`` of the other compiled integrators
    (:meth:`flexarm.simulation._driver.Integrator.run`; ``data = (params, free,
    start, value, slope)`` of the arm's right-hand side) and returns the samples of
    the physical state ``[q, qd]``.
    """

    def __init__(
        self, inner: Any, n_links: int | None = None, *, damped: bool = True
    ) -> None:
        self._inner = inner
        self._n_links = n_links
        self._damped = damped

    def run(
        self,
        t_eval: ArrayLike | SampleGrid,
        y0: ArrayLike,
        *,
        data: Any,
        basis: ModalBasis | None = None,
        **kwargs: Any,
    ) -> IntegrationResult:
        """Integrate from ``y0`` (2 N,) and sample at ``t_eval`` (see the class).

        ``t_eval`` may be a :class:`~flexarm.simulation._base.SampleGrid`, and
        streamed blocks (``on_block``) are handed over in the physical state too.
        ``basis``: the run's :func:`modal_basis` (of ``data``'s free mask and
        ``y0``, with this integrator's ``damped``) when the caller has built it
        already (``method="auto"``'s choice), default built here.
        """
        params, free = data[0], data[1]
        y = np.asarray(y0, dtype=float).ravel()
        span = kwargs.get("t_span")
        if span is not None:
            t0 = float(span[0])
        elif isinstance(t_eval, SampleGrid):
            t0 = t_eval.first()
        else:
            t0 = float(np.asarray(t_eval, dtype=float).ravel()[0])
        n = params.lengths.shape[0] if self._n_links is None else self._n_links
        if basis is None:
            basis = modal_basis(params, free, y[: y.size // 2], n, damped=self._damped)
        v0 = basis.to_modal(t0, y)

        def physical(t: FloatArray, v: FloatArray) -> FloatArray:
            samples = basis.to_state(t, v)
            samples[np.asarray(t) == t0] = y  # the initial state itself
            return samples

        consumer = kwargs.get("on_block")
        if consumer is not None:
            kwargs["on_block"] = lambda t, v: consumer(t, physical(t, v))
        te = t_eval if isinstance(t_eval, SampleGrid) else np.asarray(t_eval, float)
        res = self._inner.run(te, v0, data=modal_data(data, basis, t0), **kwargs)
        return dataclasses.replace(
            res,
            y=physical(res.t, res.y),
            y_reached=basis.to_state(res.t_reached, res.y_reached)[0],
        )


def modal_data(data: tuple[Any, ...], basis: ModalBasis, t0: float) -> tuple[Any, ...]:
    """``data`` of :func:`modal_rhs` for one run from the arm's (``(params, free,
    start, value, slope, u)``, :func:`flexarm.simulation._arm_rhs.run_data`): its
    scratch ``work`` arrays, the ``basis`` (:meth:`ModalBasis.arrays`) and the frame
    of the first step, which starts at ``t0`` [s] (fresh arrays per run: the hooks
    move the frame, and runs may share the integrator in threads)."""
    N, nz = basis.q_ref.size, 2 * basis.idx.size
    work = (np.empty(N), np.empty(N), np.empty(N), *np.empty((3, nz)))
    return (*tuple(data), work, *basis.arrays(), np.array([float(t0)]))


def modal_integrator() -> ModalIntegrator:
    """The compiled, disk-cached modal integrator of the arm (plain drive only): its
    DOP853 step built ahead of time when there is a build (:mod:`flexarm._aot`)."""
    from flexarm.simulation.dop853 import Dop853Integrator

    return ModalIntegrator(Dop853Integrator(_step_entry()))


@cache
def _step_entry() -> Entry:
    """The step of :func:`modal_integrator` (:func:`jit_step` on the JIT path)."""
    return Entry((__name__, "jit_step"))


def jit_step() -> Any:
    """The numba dispatcher of the modal integrator's DOP853 step (compiled, or
    loaded from numba's cache)."""
    from flexarm.simulation.dop853 import make_integrator

    rhs, frame, deps = _compiled()
    return make_integrator(rhs, cache=True, depends=deps, frame=frame)._step
