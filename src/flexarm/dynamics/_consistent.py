"""The consistent kinematics: its node rule and the joint positions of every kinematics.

The option ``kinematics="consistent"`` of :func:`flexarm.dynamics.assemble_model`
(``"rotation"`` and ``"foreshortening"`` apply one correction each). Same equations of
motion, same ``K``, ``D``, ``Q``, same hub, rotor and payload inertias on the same
angles as MODEL.md §3–4; only the positions change
(docs/investigations/free_shaft_nonlinearity.md):

* ``E_k = R(y_k'(l_k))``, an exact rotation (``rotation``): in complex form
  ``exp(i e_k)`` instead of ``1 + i e_k``, so ``W_i = exp(i Phi_i)``;
* inextensible axial foreshortening (``foreshortening``):
  ``p_i(x) = r_i + W_i (x - s_i(x) + i y_i(x))`` with
  ``s_i(x) = 1/2 delta_i^T G_i(x) delta_i``, ``G_i(x) = int_0^x phi_i' phi_i'^T``,
  and ``r_(i+1) = p_i(l_i)``.

The kinematics is data: :func:`consistent_params` packs the flags, and the link
integrals as sums over one Gauss–Legendre rule per link, into the
:class:`~flexarm.dynamics._kernels.KernelParams` that the one assembler
(:func:`flexarm.dynamics._kernels._assemble`, whose docstring has the formulation)
and the entry points of :mod:`flexarm.dynamics._entry` take for every kinematics.
With both flags off these parameters reproduce MODEL.md's model by a second
computation (link moments summed over the nodes instead of the modal integrals of
``LinkModes``).

References
----------
MODEL.md §3 (kinematics, here corrected to second order), §4 (energies, equations);
Kane, Ryan & Banerjee (1987), J. Guidance 10(2), 139-151 (geometric stiffening).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flexarm._jit import njit
from flexarm.dynamics._kernels import (
    _BLOCK_SCALARS,
    _FLAGS,
    _FORESHORTENING,
    _HEADER,
    _L,
    _N_LINKS,
    _REC,
    _ROTATION,
    KernelParams,
    _modal_sum,
    link_block,
    pack_params,
)
from flexarm.dynamics.kinematics import slope_gram
from flexarm.modal.shapes import LinkModes

__all__ = [
    "ConsistentParams",
    "consistent_params",
    "joint_positions",
    "joint_positions_series",
]

#: The parameters of every kinematics are one type (the flags tell them apart).
ConsistentParams = KernelParams


def consistent_params(
    base: KernelParams,
    modes: Sequence[LinkModes],
    *,
    rotation: bool = True,
    foreshortening: bool = True,
    n_nodes: int | None = None,
) -> KernelParams:
    """Pack the parameters of the second-order kinematics from the small-slope ones.

    Each link gets one Gauss–Legendre rule on ``[0, l_i]`` with
    ``ceil(max_j beta_ij l_i) + 14`` nodes. The integrands are products of up to
    four mode functions (``|z|^2`` holds ``s^2``, ``s = 1/2 delta^T G delta``); this
    rule integrates them to round-off (``M`` and ``h`` within 6e-15 of an 80-node
    rule for 2 to 8 modes, 3e-13 for 12), with 2.5-3 times fewer nodes than the
    composite rule of :func:`flexarm.modal.shapes.gauss_legendre_nodes`. The link
    moments of the Gram blocks are sums over the same nodes.

    Parameters
    ----------
    base : KernelParams
        Parameters of the same arm (hub, rotor, payload, gravity, ``K`` and ``D``).
    modes : sequence of LinkModes
        The links' assumed modes, base to tip (nodes and ``G(x)`` come from them).
    rotation, foreshortening : bool
        The two corrections (both on: ``kinematics="consistent"``).
    n_nodes : int, optional
        Nodes per link instead of the default count (tests, convergence checks).
    """
    blocks = []
    for i, lm in enumerate(modes):
        _, rho, hub_mass, hub_inertia, rotor_inertia = base.link_block(i)
        m = lm.n_modes
        k = math.ceil(float(lm.beta_l.max())) + 14 if m else 2
        xi, wi = np.polynomial.legendre.leggauss(k if n_nodes is None else n_nodes)
        x, w = 0.5 * lm.length * (xi + 1.0), 0.5 * lm.length * wi
        ph = lm.shape(x).T if m else np.zeros((x.size, 0))  # (k, m)
        rw = rho * w  # rho w_g [kg]
        u = np.concatenate([np.ones((x.size, 1)), x[:, None], ph], axis=1)
        gram = np.einsum("g,gs,gt->st", rw, u, u)
        tip_gram = slope_gram(lm, np.array([lm.length]))[0] if m else np.zeros((0, 0))
        gx = slope_gram(lm, x) if m else np.zeros((x.size, 0, 0))
        hub = (hub_mass, hub_inertia, rotor_inertia)
        blocks.append(link_block(lm, hub, gram, tip_gram, (x, rw, ph, gx)))
    payload_mass, payload_inertia, gravity = base.arm_scalars()
    return pack_params(
        blocks,
        payload_mass,
        payload_inertia,
        gravity,
        base.stiffness_matrix,
        base.damping_matrix,
        rotation=rotation,
        foreshortening=foreshortening,
    )


@njit(cache=True)
def joint_positions(q, params):
    """Joint and tip positions ``r_1 .. r_(n+1)`` [m] as complex ``X + i Y``, (n + 1,).

    ``r_(i+1) = r_i + W_i (l_i - s_i(l_i) + i y_i(l_i))`` with ``W_i`` and ``s_i`` as
    the flags of ``params`` say (module docstring).
    """
    idx = params.ints
    rv = params.real
    n = idx[_N_LINKS]
    rot = (idx[_FLAGS] & _ROTATION) != 0
    fs = (idx[_FLAGS] & _FORESHORTENING) != 0
    r = np.zeros(n + 1, np.complex128)
    theta_sum = 0.0
    prod_e = 1.0 + 0j
    for i in range(n):
        rec = _HEADER + _REC * i
        m = idx[rec]
        off = idx[rec + 1]
        blk = idx[rec + 2]
        tv = blk + _BLOCK_SCALARS
        ts = tv + m
        tg = ts + 2 * m
        theta_sum += q[i]
        W = complex(np.cos(theta_sum), np.sin(theta_sum)) * prod_e
        y = _modal_sum(rv, tv, q, off, m)  # y_i(l_i)
        e = _modal_sum(rv, ts, q, off, m)  # y_i'(l_i)
        s = 0.0  # s_i(l_i)
        if fs:
            for j in range(m):
                s += 0.5 * q[off + j] * _modal_sum(rv, tg + j * m, q, off, m)
        r[i + 1] = r[i] + W * complex(rv[blk + _L] - s, y)
        prod_e *= complex(np.cos(e), np.sin(e)) if rot else complex(1.0, e)
    return r


@njit(cache=True)
def joint_positions_series(q, params):
    """:func:`joint_positions` per column of ``q`` (N, n_t): (n + 1, n_t), complex."""
    n = params.ints[_N_LINKS]
    n_t = q.shape[1]
    out = np.empty((n + 1, n_t), np.complex128)
    for t in range(n_t):
        out[:, t] = joint_positions(np.ascontiguousarray(q[:, t]), params)
    return out
