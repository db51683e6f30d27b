"""Normalised mode shapes of one link and the modal integrals the model needs.

The shapes are held in a numerically stable basis (MODEL.md §2): with
``u = beta x`` and ``Omega = beta l``,

    phi(x) = c0 cos(u) + c1 sin(u) + c2 exp(-u) + c3 exp(u - Omega),

every basis function bounded by 1 on [0, l], so that high modes keep full precision
(the sin/cos/sinh/cosh form loses it: cosh(beta l) ~ 1e8 by the sixth mode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.description.tip_load import TipLoad

__all__ = ["LinkModes", "gauss_legendre_nodes"]


def gauss_legendre_nodes(
    length: float, omega_max: float
) -> tuple[FloatArray, FloatArray]:
    """Composite Gauss–Legendre nodes and weights on [0, length].

    Panels are sized to the shortest wavelength (``omega_max = beta l`` of the
    highest mode) so that products of two modes integrate to round-off.
    """
    n_panels = max(4, math.ceil(omega_max / 2.0))
    xi, wi = np.polynomial.legendre.leggauss(12)
    edges = np.linspace(0.0, length, n_panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    x = (mid[:, None] + half[:, None] * xi[None, :]).ravel()
    w = (half[:, None] * wi[None, :]).ravel()
    return x, w


@dataclass(frozen=True, kw_only=True, eq=False)
class LinkModes:
    """Natural frequencies and normalised mode shapes of one link.

    Attributes
    ----------
    length, linear_density, flexural_rigidity : float
        ``l`` [m], ``rho`` [kg/m], ``EI`` [N m^2].
    stiffness : float
        Coupling stiffness ``sigma`` [N m/rad], ``inf`` for the clamped case.
    tip : TipLoad
        Tip load used in the boundary conditions.
    scale : float
        Normalisation constant ``P`` [kg] of (16).
    beta_l : ndarray, shape (m,)
        Frequency parameters ``Omega_j = beta_j l`` [-], ascending.
    coefficients : ndarray, shape (m, 4)
        Coefficients of each normalised mode in the stable basis (module docstring).
        With ``P`` in kg the shapes are dimensionless and ``delta`` is in m.
    base_inertia : float
        ``J_h`` [kg m^2] in the base condition and in (16) (the hub basis,
        :func:`flexarm.modal.analysis.link_modes`); 0 for MODEL.md §2's basis.
    """

    length: float
    linear_density: float
    flexural_rigidity: float
    stiffness: float
    tip: TipLoad
    scale: float
    beta_l: FloatArray
    coefficients: FloatArray
    base_inertia: float = 0.0

    # ------------------------------------------------------------------ sizes
    @property
    def n_modes(self) -> int:
        """Number of modes m."""
        return int(self.beta_l.shape[0])

    @property
    def beta(self) -> FloatArray:
        """Wavenumbers ``beta_j`` [1/m], shape (m,)."""
        return self.beta_l / self.length

    @property
    def omega(self) -> FloatArray:
        """Natural frequencies ``w_j = beta_j^2 sqrt(EI / rho)`` [rad/s], shape (m,)."""
        return self.beta**2 * math.sqrt(self.flexural_rigidity / self.linear_density)

    @property
    def frequencies_hz(self) -> FloatArray:
        """Natural frequencies [Hz], shape (m,)."""
        return self.omega / (2.0 * math.pi)

    # ----------------------------------------------------------------- shapes
    def shape(self, x: ArrayLike, derivative: int = 0) -> FloatArray:
        """``d^k phi_j / dx^k`` at the points ``x`` [m].

        Returns an array of shape (m, len(x)), by mode then point; units 1/m^k.
        """
        if derivative not in (0, 1, 2, 3):
            raise ValueError("`derivative` must be 0, 1, 2 or 3")
        xs = np.atleast_1d(np.asarray(x, dtype=float))
        b = self.beta[:, None]
        u = b * xs[None, :]
        k = derivative
        shift = 0.5 * math.pi * k
        basis = (
            np.cos(u + shift),
            np.sin(u + shift),
            (-1.0) ** k * np.exp(-u),
            np.exp(u - self.beta_l[:, None]),
        )
        c = self.coefficients
        val = sum(c[:, i : i + 1] * basis[i] for i in range(4))
        return np.asarray(val * b**k, dtype=float)

    # -------------------------------------------------------------- integrals
    @cached_property
    def _quadrature(self) -> tuple[FloatArray, FloatArray]:
        omax = float(self.beta_l.max()) if self.n_modes else 1.0
        return gauss_legendre_nodes(self.length, omax)

    @cached_property
    def tip_value(self) -> FloatArray:
        """``phi_j(l)`` [-], shape (m,)."""
        return self.shape([self.length])[:, 0]

    @cached_property
    def tip_slope(self) -> FloatArray:
        """``phi_j'(l)`` [1/m], shape (m,)."""
        return self.shape([self.length], 1)[:, 0]

    @cached_property
    def base_slope(self) -> FloatArray:
        """``phi_j'(0)`` [1/m], shape (m,); exactly 0 for the clamped coupling."""
        if math.isinf(self.stiffness):
            return np.zeros(self.n_modes)
        return self.shape([0.0], 1)[:, 0]

    @cached_property
    def int_rho_phi(self) -> FloatArray:
        """``int_0^l rho phi_j dx`` [kg], shape (m,)."""
        x, w = self._quadrature
        return self.linear_density * self.shape(x) @ w

    @cached_property
    def int_rho_x_phi(self) -> FloatArray:
        """``int_0^l rho x phi_j dx`` [kg m], shape (m,) — the paper's (1.b)."""
        x, w = self._quadrature
        return self.linear_density * self.shape(x) @ (w * x)

    @cached_property
    def int_rho_phi_phi(self) -> FloatArray:
        """``int_0^l rho phi_j phi_k dx`` [kg], shape (m, m) — the paper's (1.d)."""
        x, w = self._quadrature
        p = self.shape(x)
        return self.linear_density * (p * w) @ p.T

    @cached_property
    def int_ei_ddphi_ddphi(self) -> FloatArray:
        """``int_0^l EI phi_j'' phi_k'' dx`` [N m], shape (m, m)."""
        x, w = self._quadrature
        p = self.shape(x, 2)
        return self.flexural_rigidity * (p * w) @ p.T

    def mass_gram(self) -> FloatArray:
        """Left side of the normalisation (16) [kg], shape (m, m); equals ``P I``.

        With a ``base_inertia`` (hub basis) it includes
        ``J_h phi_j'(0) phi_k'(0)``.
        """
        a, s = self.tip_value, self.tip_slope
        t = self.tip
        out = (
            self.int_rho_phi_phi
            + t.mass * np.outer(a, a)
            + t.inertia * np.outer(s, s)
            + t.coupling * (np.outer(a, s) + np.outer(s, a))
        )
        if self.base_inertia != 0.0:
            out = out + self.base_inertia * np.outer(self.base_slope, self.base_slope)
        return out

    def stiffness_gram(self) -> FloatArray:
        """Left side of (17) [N m], shape (m, m); equals ``P diag(w^2)``."""
        out = self.int_ei_ddphi_ddphi.copy()
        if not math.isinf(self.stiffness):
            out += self.stiffness * np.outer(self.base_slope, self.base_slope)
        return out

    @property
    def modal_stiffness(self) -> FloatArray:
        """``K_i = diag(P w_j^2)`` [N/m], shape (m, m) — the exact form of (17)."""
        return np.diag(self.scale * self.omega**2)
