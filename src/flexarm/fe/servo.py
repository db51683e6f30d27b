"""The finite-element arm under joint PD loops (MODEL.md §7, servo shafts).

Each shaft i gets its own rotation DOF (carrying its rotor inertia ``J_r``, possibly
zero), coupled to the link-side bracket by the spring ``sigma_i`` as in
:func:`flexarm.fe.arm.arm_fe_model`, and the loop
``u_i = -kp_i theta_i - kd_i theta_i_dot`` acts on the joint angle ``theta_i`` (shaft i
minus the tip of link i-1, the output row ``"Joint angle theta_i [rad]"``), torque on
the shaft and reaction on link i-1. The linear closed loop

    M zdd + D zd + (K + sum_i kp_i c_i c_i^T) z = 0,    D = sum_i kd_i c_i c_i^T,

is a descriptor system when a shaft is massless (``M`` singular on its DOF: the
shaft's equation is first order, ``kd theta_dot + ...``): its eigenvalues are the
finite ones of the pencil ``(A, E)``, ``E = diag(I, M)``. A joint with ``sigma = 0``
drives only its shaft (MODEL.md §7): no loop acts on the link there.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.linalg

from flexarm import _validate as v
from flexarm._typing import ArrayLike
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_fe_model

__all__ = ["servo_poles_fe"]

#: Placeholder rotor inertia [kg m^2] that gives a massless shaft its DOF; it is
#: taken off the reduced mass matrix again exactly.
_PLACEHOLDER = 1.0


def servo_poles_fe(
    arm: ArmDescription,
    kp: ArrayLike,
    kd: ArrayLike,
    *,
    n_elements: int = 32,
) -> np.ndarray:
    """Closed-loop eigenvalues [1/s] of the FE arm under joint PD loops.

    Parameters
    ----------
    arm : ArmDescription
        The arm (no gravity).
    kp, kd : array_like, shape (n,), or float
        Gains [N m/rad, N m s/rad], >= 0.
    n_elements : int
        Elements per link.

    Returns
    -------
    ndarray, complex
        The finite eigenvalues, sorted by modulus (infinite ones of massless
        shafts without damping are dropped).
    """
    if not isinstance(arm, ArmDescription):
        raise ParameterError("`arm` must be an ArmDescription")
    n = arm.n_links
    kp_v, kd_v = v.servo_gains("kp", kp, n), v.servo_gains("kd", kd, n)
    placeholder = [j.rotor_inertia == 0.0 and j.stiffness > 0.0 for j in arm.joints]
    joints = tuple(
        dataclasses.replace(j, rotor_inertia=_PLACEHOLDER) if p else j
        for j, p in zip(arm.joints, placeholder, strict=True)
    )
    model = arm_fe_model(
        dataclasses.replace(arm, joints=joints), shafts="free", n_elements=n_elements
    )
    M = model.mass_matrix.copy()
    K = model.stiffness_matrix.copy()
    D = np.zeros_like(K)
    for i in range(n):
        shaft = model.shaft_dofs[i]
        if placeholder[i] and shaft is not None:
            t = model.transform[shaft]
            M -= _PLACEHOLDER * np.outer(t, t)
        if arm.joints[i].stiffness == 0.0:
            continue  # a hinge: the loop drives only its shaft (MODEL.md §7)
        c = model.output_matrix(f"Joint angle theta_{i + 1} [rad]")
        K += kp_v[i] * np.outer(c, c)
        D += kd_v[i] * np.outer(c, c)
    N = K.shape[0]
    A = np.block([[np.zeros((N, N)), np.eye(N)], [-K, -D]])
    E = scipy.linalg.block_diag(np.eye(N), M)
    lam = scipy.linalg.eigvals(A, E)
    lam = lam[np.isfinite(lam)]
    scale = max(1.0, float(np.abs(lam).max(initial=0.0)))
    lam = lam[np.abs(lam) < 1e10 * scale] if math.isfinite(scale) else lam
    return lam[np.argsort(np.abs(lam), kind="stable")]
