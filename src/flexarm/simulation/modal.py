"""The modal integrator: DOP853 on the arm's linear modes, propagated exactly.

An undamped arm with held shafts is a near-linear oscillator: about the undeformed
configuration ``q*`` its free coordinates obey ``M0 qdd + K0 q = r(q, qd)`` with
``M0 = M(q*)`` and ``K0`` on the free coordinates (MODEL.md §4), and the remainder
``r`` is of second order in the deflections. An explicit method must resolve every
mode (to 56 Hz on the held Table 1 arm) to the tolerance for the whole run. Here the
linear part is propagated exactly instead (a Lawson, or integrating-factor, method;
Hochbruck & Ostermann, *Exponential integrators*, Acta Numerica 19, 2010, sec. 2.7):
in the modes ``q = q* + Phi eta`` of ``K0 Phi = M0 Phi Omega^2``

    eta_j'' + w_j^2 eta_j = psi_j(eta, eta', t),   psi = Phi^-1 qdd + Omega^2 eta

with ``qdd`` the full forward dynamics (every nonlinearity, damping, gravity and
the torque are in ``psi``: the equations are the same, only the split differs), and
the variables ``v = R(-t) [eta, eta']``, ``R(t)`` the exact flow of the linear
oscillators (per mode ``[[cos wt, sin(wt)/w], [-w sin wt, cos wt]]``), obey

    v' = R(-t) [0, psi(R(t) v, t)],

which varies as slowly as ``psi`` is small. DOP853 (:mod:`flexarm.simulation.dop853`,
its step control and dense output unchanged) integrates ``v``; the samples are mapped
back exactly. A mode of zero frequency (a free shaft without a spring) is left
unsplit (``eta' = eta'``, ``eta'' = psi``).

The columns of ``Phi`` are scaled to a largest entry of 1, so ``eta`` carries the
unit of the coordinate it moves most (m or rad) and ``rtol``, ``atol`` mean what they
mean for the other integrators (the error is measured on ``v``, the modal amplitudes).

When it pays (measured, ``benchmarks/work_precision.py``): held shafts, no or light
damping — the Table 1 arm held, undamped, 2 s at rtol 1e-8: 10 645 evaluations and an
error of 4e-12 against a rtol-1e-12 reference, against 15 409 and 2e-10 for DOP853.
With free massless shafts the remainder is large (a fifth of the linear forces: the
arm swings as a mechanism) and it gains nothing;
:func:`~flexarm.simulation.method.choose_method` takes it only when the
linearisation has no zero and no damped mode.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.simulation._base import IntegrationResult, SampleGrid

__all__ = ["ModalBasis", "ModalIntegrator", "modal_basis", "modal_integrator"]


# ---------------------------------------------------------------- compiled parts
def modal_rhs(t, v, seg, data, out):  # pragma: no cover - compiled
    """``dv/dt`` (2 nf,) of the modal variables ``v`` into ``out``.

    ``data = (params, free, start, value, slope, q_ref, idx, phi, phi_inv, omega)``:
    those of the arm's right-hand side (``_arm_rhs.arm_rhs``), then the coordinates
    ``q_ref`` (N,) about which the modes are taken (held entries are the held
    angles), the free coordinates ``idx`` (nf,), the mode shapes ``phi`` (nf, nf),
    their inverse and the frequencies ``omega`` (nf,) [rad/s].
    """
    params, free, start, value, slope, q_ref, idx, phi, phi_inv, omega = data
    N = q_ref.shape[0]
    nf = idx.shape[0]
    n_u = value.shape[1]
    ws = np.empty(3 * N + n_u + 4 * nf)
    q = ws[:N]
    qd = ws[N : 2 * N]
    qdd = ws[2 * N : 3 * N]
    u = ws[3 * N : 3 * N + n_u]
    eta = ws[3 * N + n_u : 3 * N + n_u + nf]
    etad = ws[3 * N + n_u + nf : 3 * N + n_u + 2 * nf]
    cs = ws[3 * N + n_u + 2 * nf : 3 * N + n_u + 3 * nf]
    sn = ws[3 * N + n_u + 3 * nf :]
    dt = t - start[seg]
    for i in range(n_u):
        u[i] = value[seg, i] + dt * slope[seg, i]
    for j in range(nf):  # [eta, eta'] = R(t) v
        w = omega[j]
        a = v[j]
        b = v[nf + j]
        if w > 0.0:
            c = math.cos(w * t)
            s = math.sin(w * t)
            cs[j] = c
            sn[j] = s
            eta[j] = c * a + (s / w) * b
            etad[j] = c * b - (w * s) * a
        else:
            eta[j] = a
            etad[j] = b
    for k in range(N):
        q[k] = q_ref[k]
        qd[k] = 0.0
    for r in range(nf):
        acc = 0.0
        accd = 0.0
        for j in range(nf):
            acc += phi[r, j] * eta[j]
            accd += phi[r, j] * etad[j]
        k = idx[r]
        q[k] += acc
        qd[k] = accd
    forward_dynamics_into(q, qd, u, free, params, qdd)
    for j in range(nf):  # psi = Phi^-1 qdd + Omega^2 eta; dv = R(-t) [0, psi]
        psi = 0.0
        for r in range(nf):
            psi += phi_inv[j, r] * qdd[idx[r]]
        w = omega[j]
        if w > 0.0:
            psi += w * w * eta[j]
            out[j] = -(sn[j] / w) * psi
            out[nf + j] = cs[j] * psi
        else:
            out[j] = etad[j]
            out[nf + j] = psi


def forward_dynamics_into(q, qd, u, free, params, out):  # pragma: no cover
    raise NotImplementedError  # placeholder, bound to the kernel per compile


@cache
def _compiled_rhs() -> tuple[Any, tuple[str, ...]]:
    """The jitted, disk-cached :func:`modal_rhs` and the files it depends on."""
    import numba

    from flexarm.dynamics import _entry
    from flexarm.simulation._jit import _fingerprint, clone

    deps = tuple(dict.fromkeys((*_entry.SOURCES, __file__)))
    glb = dict(globals())
    glb["forward_dynamics_into"] = _entry.forward_dynamics_into
    # inlined into the integrator's stages: the packed parameters are unpacked
    # once per step routine, not taken and released per evaluation
    fn = clone(modal_rhs, glb, f"entry_{_fingerprint(modal_rhs, deps)}")
    return numba.njit(cache=True, inline="always")(fn), deps


# ---------------------------------------------------------------- the basis
@dataclasses.dataclass(frozen=True, eq=False)
class ModalBasis:
    """The linear modes the modal integrator propagates exactly.

    Attributes
    ----------
    q_ref : ndarray, shape (N,)
        Configuration linearised about [rad, m]: the initial joint angles, every
        modal coordinate zero (the undeformed arm).
    idx : ndarray of int64, shape (nf,)
        The free coordinates.
    phi : ndarray, shape (nf, nf)
        Mode shapes (columns, largest entry 1) on the free coordinates.
    phi_inv : ndarray, shape (nf, nf)
        Their inverse.
    omega : ndarray, shape (nf,)
        Frequencies [rad/s], ascending (0 for a mode without stiffness).
    """

    q_ref: FloatArray
    idx: np.ndarray
    phi: FloatArray
    phi_inv: FloatArray
    omega: FloatArray

    def to_modal(self, t: float, y: FloatArray) -> FloatArray:
        """The modal variables ``v`` (2 nf,) of the state ``y = [q, qd]`` at ``t``."""
        N = self.q_ref.size
        eta = self.phi_inv @ (y[:N][self.idx] - self.q_ref[self.idx])
        etad = self.phi_inv @ y[N:][self.idx]
        c, s_w, w_s = self._flow(-t)
        return np.concatenate([c * eta + s_w * etad, c * etad + w_s * eta])

    def to_state(self, t: ArrayLike, v: FloatArray) -> FloatArray:
        """The states ``[q, qd]`` (n_t, 2 N) of modal variables ``v`` (n_t, 2 nf)."""
        tt = np.asarray(t, dtype=float).reshape(-1, 1)
        nf = self.idx.size
        N = self.q_ref.size
        if tt.shape[0] == 0:  # a streamed run keeps no samples of its own
            return np.zeros((0, 2 * N))
        v = np.asarray(v, dtype=float).reshape(tt.shape[0], -1)
        c, s_w, w_s = self._flow(tt)
        a, b = v[:, :nf], v[:, nf:]
        eta = c * a + s_w * b
        etad = c * b + w_s * a
        y = np.zeros((tt.shape[0], 2 * N))
        y[:, :N] = self.q_ref
        y[:, self.idx] += eta @ self.phi.T
        y[:, N + self.idx] = etad @ self.phi.T
        return y

    def _flow(self, t: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``cos wt``, ``sin(wt)/w``, ``-w sin wt`` of ``R(t)`` (identity at w = 0)."""
        w = self.omega
        pos = w > 0.0
        c = np.where(pos, np.cos(w * t), 1.0)
        s = np.sin(w * t)
        s_w = np.where(pos, s / np.where(pos, w, 1.0), 0.0)
        return c, s_w, -w * s


def modal_basis(
    params: Any, free: np.ndarray, q0: FloatArray, n_links: int
) -> ModalBasis:
    """The modes of ``K0 Phi = M0 Phi Omega^2`` on the free coordinates.

    ``M0 = M(q*)``, ``K0 = K`` on the free coordinates, ``q*`` = ``q0`` with every
    modal coordinate set to zero (the first ``n_links`` entries are joint angles).
    A mass matrix that is not positive definite or finite gives the trivial basis
    (identity, zero frequencies: the plain equations), so that the run itself
    reports the failure.
    """
    from flexarm.dynamics import _entry

    free = np.asarray(free, dtype=bool)
    idx = np.flatnonzero(free).astype(np.int64)
    nf = idx.size
    q_ref = np.array(q0, dtype=float)
    q_ref[n_links:] = 0.0
    trivial = ModalBasis(q_ref, idx, np.eye(nf), np.eye(nf), np.zeros(nf))
    M0 = _entry.mass_matrix(np.ascontiguousarray(q_ref), params)[np.ix_(idx, idx)]
    K0 = np.asarray(params.stiffness_matrix, dtype=float)[np.ix_(idx, idx)]
    if not (np.all(np.isfinite(M0)) and np.all(np.isfinite(K0))):
        return trivial
    try:
        L = np.linalg.cholesky(M0)
    except np.linalg.LinAlgError:
        return trivial
    Li = np.linalg.inv(L)
    w2, V = np.linalg.eigh(Li @ K0 @ Li.T)
    phi = Li.T @ V
    phi /= phi[np.argmax(np.abs(phi), axis=0), np.arange(nf)]  # largest entry 1
    try:
        phi_inv = np.linalg.inv(phi)
    except np.linalg.LinAlgError:
        return trivial
    omega = np.sqrt(np.clip(w2, 0.0, None))
    omega[omega < 1e-9 * max(1.0, float(omega.max(initial=0.0)))] = 0.0
    return ModalBasis(
        q_ref,
        idx,
        np.ascontiguousarray(phi),
        np.ascontiguousarray(phi_inv),
        np.ascontiguousarray(omega),
    )


class ModalIntegrator:
    """DOP853 on the modal variables of the arm (module docstring).

    ``run`` takes the arguments and the ``data`` of the other compiled integrators
    (:meth:`flexarm.simulation._driver.Integrator.run`; ``data = (params, free,
    start, value, slope)`` of the arm's right-hand side) and returns the samples of
    the physical state ``[q, qd]``.
    """

    def __init__(self, inner: Any, n_links: int | None = None) -> None:
        self._inner = inner
        self._n_links = n_links

    def run(
        self,
        t_eval: ArrayLike | SampleGrid,
        y0: ArrayLike,
        *,
        data: Any,
        **kwargs: Any,
    ) -> IntegrationResult:
        """Integrate from ``y0`` (2 N,) and sample at ``t_eval`` (see the class).

        ``t_eval`` may be a :class:`~flexarm.simulation._base.SampleGrid`, and
        streamed blocks (``on_block``) are handed over in the physical state too.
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
        basis = modal_basis(params, free, y[: y.size // 2], n)
        v0 = basis.to_modal(t0, y)
        extra = (basis.q_ref, basis.idx, basis.phi, basis.phi_inv, basis.omega)

        def physical(t: FloatArray, v: FloatArray) -> FloatArray:
            samples = basis.to_state(t, v)
            samples[np.asarray(t) == t0] = y  # the initial state itself
            return samples

        consumer = kwargs.get("on_block")
        if consumer is not None:
            kwargs["on_block"] = lambda t, v: consumer(t, physical(t, v))
        te = t_eval if isinstance(t_eval, SampleGrid) else np.asarray(t_eval, float)
        res = self._inner.run(te, v0, data=(*tuple(data), *extra), **kwargs)
        return dataclasses.replace(
            res,
            y=physical(res.t, res.y),
            y_reached=basis.to_state(res.t_reached, res.y_reached)[0],
        )


def modal_integrator() -> ModalIntegrator:
    """The compiled, disk-cached modal integrator of the arm (plain drive only)."""
    from flexarm.simulation.dop853 import make_integrator

    rhs, deps = _compiled_rhs()
    return ModalIntegrator(make_integrator(rhs, cache=True, depends=deps))
