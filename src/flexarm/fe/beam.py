"""Euler–Bernoulli Hermite cubic beam elements and a one-link FE frequency solver.

The finite-element reference for the per-link modal problem of MODEL.md §2: a
uniform beam with ``v(0) = 0``, a torsional spring ``sigma`` from the base rotation
to ground, and a rigid tip body of mass matrix ``[[M_L, MD], [MD, J_L]]`` on
``(v(l), v'(l))``. Independent of the frequency equation (13)–(15), so it checks it.

References
----------
MODEL.md §2 (boundary conditions, normalisation (16), (17)); the element matrices
are the classical consistent Hermite cubic ones (e.g. Przemieniecki, *Theory of
Matrix Structural Analysis*, 1968, §5 and §11), re-derived symbolically in
``tests/validation/test_beam_fe.py``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from flexarm._typing import FloatArray
from flexarm.description import FlexibleLink, TipLoad
from flexarm.description.link_problem import link_problem, loose_link_form
from flexarm.exceptions import ParameterError

__all__ = [
    "MeshConvergence",
    "beam_matrices",
    "hermite_mass_matrix",
    "hermite_stiffness_matrix",
    "link_frequencies_converged",
    "link_frequencies_fe",
    "lowest_eigenpairs",
    "observed_order",
    "richardson_extrapolate",
]

#: Convergence order of Hermite cubic frequencies in the element size h.
HERMITE_ORDER = 4.0


# --------------------------------------------------------------------- validation
def _positive(name: str, value: object) -> float:
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise ParameterError(f"`{name}` must be a number > 0; got {value!r}") from err
    if not (0.0 < out < math.inf):
        raise ParameterError(f"`{name}` must be positive and finite (> 0); got {out:g}")
    return out


def _count(name: str, value: object, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterError(
            f"`{name}` must be an integer in [{low}, {high}]; got {value!r}"
        )
    out = int(value)
    if not low <= out <= high:
        raise ParameterError(
            f"`{name}` must be an integer in [{low}, {high}]; got {out}"
        )
    return out


# ----------------------------------------------------------------------- elements
def hermite_stiffness_matrix(length: float, flexural_rigidity: float) -> FloatArray:
    """Bending stiffness matrix of one Hermite cubic element.

    Parameters
    ----------
    length : float
        Element length ``h`` [m].
    flexural_rigidity : float
        ``EI`` [N m^2].

    Returns
    -------
    ndarray, shape (4, 4)
        ``int_0^h EI N_i'' N_j'' dx`` on the DOFs ``(v_1, theta_1, v_2, theta_2)``
        [N/m, N, N m by row/column kind].
    """
    h = _positive("length", length)
    ei = _positive("flexural_rigidity", flexural_rigidity)
    k = np.array(
        [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
        ]
    )
    return ei / h**3 * k


def hermite_mass_matrix(length: float, linear_density: float) -> FloatArray:
    """Consistent translational mass matrix of one Hermite cubic element.

    Parameters
    ----------
    length, linear_density : float
        Element length ``h`` [m] and ``rho`` [kg/m].

    Returns
    -------
    ndarray, shape (4, 4)
        ``int_0^h rho N_i N_j dx`` on ``(v_1, theta_1, v_2, theta_2)``.
        Rotary inertia of the section is neglected (Euler–Bernoulli).
    """
    h = _positive("length", length)
    rho = _positive("linear_density", linear_density)
    m = np.array(
        [
            [156.0, 22.0 * h, 54.0, -13.0 * h],
            [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
            [54.0, 13.0 * h, 156.0, -22.0 * h],
            [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
        ]
    )
    return rho * h / 420.0 * m


def beam_matrices(
    length: float, linear_density: float, flexural_rigidity: float, n_elements: int
) -> tuple[FloatArray, FloatArray]:
    """Assembled stiffness and mass of a uniform beam, no boundary conditions.

    Parameters
    ----------
    length, linear_density, flexural_rigidity : float
        Beam length ``l`` [m], ``rho`` [kg/m] and ``EI`` [N m^2].
    n_elements : int
        Number of equal elements.

    Returns
    -------
    K, M : ndarray, shape (2 (n_elements + 1), 2 (n_elements + 1))
        Global matrices on ``(v_0, theta_0, v_1, theta_1, ..., v_n, theta_n)``,
        node 0 at the base ``x = 0``.
    """
    n = _count("n_elements", n_elements, 1, 100_000)
    h = _positive("length", length) / n
    ke = hermite_stiffness_matrix(h, flexural_rigidity)
    me = hermite_mass_matrix(h, linear_density)
    size = 2 * (n + 1)
    K = np.zeros((size, size))
    M = np.zeros((size, size))
    for e in range(n):
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += ke
        M[s, s] += me
    return K, M


# ------------------------------------------------------------------ link problem
def _link_boundary_conditions(
    K: FloatArray, M: FloatArray, stiffness: float, tip_body: FloatArray
) -> tuple[FloatArray, FloatArray, int]:
    """The link problem on an assembled beam ``(K, M)``: reduced matrices, rigid modes.

    ``v(0) = 0``, the spring ``stiffness`` from the base rotation to ground (``inf``
    clamps it), and the 2x2 ``tip_body`` mass on ``(v(l), v'(l))``; the count is
    that of the zero-frequency modes to drop (1 for a hinge).
    """
    tip = slice(-2, None)
    M[tip, tip] += tip_body
    if math.isinf(stiffness):
        keep = np.arange(2, K.shape[0])  # v_0 = theta_0 = 0 exactly
        n_rigid = 0
    else:
        K[1, 1] += stiffness
        keep = np.arange(1, K.shape[0])  # v_0 = 0
        n_rigid = 1 if stiffness == 0.0 else 0
    return K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], n_rigid


@loose_link_form
def link_frequencies_fe(
    link: FlexibleLink,
    stiffness: float,
    tip: TipLoad | None = None,
    *,
    n_elements: int = 64,
    n_modes: int = 6,
) -> FloatArray:
    """Natural frequencies of one link by Hermite cubic finite elements.

    The beam has ``v(0) = 0``, a torsional spring ``stiffness`` between its base
    rotation and ground, and a rigid tip body with mass matrix
    ``[[M_L, MD], [MD, J_L]]`` on ``(v(l), v'(l))`` — the problem of MODEL.md §2
    whose exact roots are (13).

    Parameters
    ----------
    link : FlexibleLink
        The link: ``l`` [m], ``rho`` [kg/m], ``EI`` [N m^2].
    stiffness : float
        Coupling stiffness ``sigma`` [N m/rad] in [0, inf]. ``inf`` removes the base
        rotation exactly (clamp); ``0`` leaves it free (hinge) and the
        zero-frequency rigid rotation is dropped.
    tip : TipLoad, optional
        The tip body ``M_L`` [kg], ``J_L`` about the tip [kg m^2], ``MD`` [kg m];
        default none.
    n_elements : int, optional
        Number of equal elements (1..100000).
    n_modes : int, optional
        Number of frequencies returned (at most the number of free DOFs).

    Returns
    -------
    ndarray, shape (n_modes,)
        Natural frequencies ``omega`` [rad/s], ascending. They converge from above
        as ``h^4`` (Rayleigh–Ritz with consistent mass).

    Raises
    ------
    ParameterError
        A ``link`` or ``tip`` of the wrong type, a stiffness out of range, or
        mode/element counts out of range (the link and the tip body checked their
        own fields when they were built).
    """
    link, sigma, tip = link_problem(link, stiffness, tip)
    l, rho, ei = link.length, link.linear_density, link.flexural_rigidity
    m_l, j_l, md = tip.mass, tip.inertia, tip.coupling
    n_el = _count("n_elements", n_elements, 1, 100_000)
    K, M = beam_matrices(l, rho, ei, n_el)
    tip_body = np.array([[m_l, md], [md, j_l]])
    K, M, n_rigid = _link_boundary_conditions(K, M, sigma, tip_body)
    n_max = K.shape[0] - n_rigid
    k = _count("n_modes", n_modes, 1, n_max)
    lam, _ = lowest_eigenpairs(K, M, n_rigid + k, shift=ei / (rho * l**4))
    return np.sqrt(np.clip(lam[n_rigid:], 0.0, None))


def lowest_eigenpairs(
    K: FloatArray, M: FloatArray, count: int, shift: float, vectors: bool = False
) -> tuple[FloatArray, FloatArray | None]:
    """Lowest eigenpairs of ``K x = lambda M x`` in shift-invert form.

    Solves ``M x = mu (K + shift M) x`` for the largest ``mu``, so that the
    Cholesky factor is that of the (shifted) stiffness: the low modes keep full
    precision on fine meshes, where the direct form loses ~``n^4`` eps to
    round-off (MODEL.md §2).

    Parameters
    ----------
    K, M : ndarray, shape (N, N)
        Symmetric stiffness (positive semi-definite) and mass (positive definite).
    count : int
        Number of eigenpairs.
    shift : float
        ``s > 0`` with ``K + s M`` positive definite; best of the order of the
        lowest eigenvalue [1/s^2].
    vectors : bool, optional
        Also return the eigenvectors (M-orthonormal).

    Returns
    -------
    lam : ndarray, shape (count,)
        Eigenvalues ``lambda = omega^2`` [rad^2/s^2], ascending.
    X : ndarray, shape (N, count) or None
        Eigenvectors by DOF, then mode, with ``X^T M X = I``.
    """
    n = K.shape[0]
    mu, X = scipy.linalg.eigh(
        M,
        K + shift * M,
        subset_by_index=[n - count, n - 1],
        eigvals_only=False,
    )
    order = np.argsort(mu)[::-1]
    mu = mu[order]
    lam = 1.0 / mu - shift
    if not vectors:
        return lam, None
    X = X[:, order]
    # eigh normalises X^T (K + s M) X = I; rescale to X^T M X = I.
    X = X / np.sqrt(np.einsum("ij,ij->j", X, M @ X))
    return lam, X


# ------------------------------------------------------------ mesh convergence
def richardson_extrapolate(
    coarse: FloatArray | float,
    fine: FloatArray | float,
    ratio: float = 2.0,
    order: float = HERMITE_ORDER,
) -> FloatArray:
    """Richardson extrapolation of a quantity converging as ``h^order``.

    Parameters
    ----------
    coarse, fine : array_like
        Values on meshes of size ``h`` and ``h / ratio`` (same shape).
    ratio : float, optional
        Mesh refinement ratio (> 1).
    order : float, optional
        Convergence order ``p`` (> 0); 4 for Hermite cubic frequencies.

    Returns
    -------
    ndarray
        ``fine + (fine - coarse) / (ratio^p - 1)``, the ``h -> 0`` estimate.
    """
    r = _positive("ratio", ratio)
    if r <= 1.0:
        raise ParameterError(f"`ratio` must be > 1; got {r:g}")
    p = _positive("order", order)
    c = np.asarray(coarse, dtype=float)
    f = np.asarray(fine, dtype=float)
    return np.asarray(f + (f - c) / (r**p - 1.0), dtype=float)


def observed_order(
    coarse: FloatArray | float,
    medium: FloatArray | float,
    fine: FloatArray | float,
    ratio: float = 2.0,
) -> FloatArray:
    """Observed convergence order from three meshes ``h``, ``h/r``, ``h/r^2``.

    Returns
    -------
    ndarray
        ``log(|coarse - medium| / |medium - fine|) / log(ratio)`` [-].
    """
    r = _positive("ratio", ratio)
    if r <= 1.0:
        raise ParameterError(f"`ratio` must be > 1; got {r:g}")
    c = np.asarray(coarse, dtype=float)
    m = np.asarray(medium, dtype=float)
    f = np.asarray(fine, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.log(np.abs(c - m) / np.abs(m - f)) / math.log(r)
    return np.asarray(out, dtype=float)


@dataclass(frozen=True, kw_only=True)
class MeshConvergence:
    """Frequencies on a sequence of meshes and their Richardson limit.

    Attributes
    ----------
    n_elements : tuple of int
        Element counts, each twice the previous.
    frequencies : ndarray, shape (n_meshes, n_modes)
        ``omega`` [rad/s] by mesh, then mode.
    extrapolated : ndarray, shape (n_modes,)
        Richardson limit from the two finest meshes [rad/s].
    observed_order : ndarray, shape (n_modes,)
        Order seen on the three finest meshes (nan with two meshes) [-].
    relative_error : ndarray, shape (n_modes,)
        ``|finest - extrapolated| / extrapolated``: the error of the finest mesh.
    """

    n_elements: tuple[int, ...]
    frequencies: FloatArray
    extrapolated: FloatArray
    observed_order: FloatArray
    relative_error: FloatArray

    @classmethod
    def from_meshes(
        cls, n_elements: tuple[int, ...], frequencies: Sequence[FloatArray]
    ) -> MeshConvergence:
        """Richardson limit and observed order of ``frequencies`` [rad/s] by mesh."""
        freqs = np.vstack(frequencies)
        limit = richardson_extrapolate(freqs[-2], freqs[-1])
        order = (
            observed_order(freqs[-3], freqs[-2], freqs[-1])
            if len(n_elements) >= 3
            else np.full(freqs.shape[1], np.nan)
        )
        return cls(
            n_elements=n_elements,
            frequencies=freqs,
            extrapolated=limit,
            observed_order=order,
            relative_error=np.abs(freqs[-1] - limit) / limit,
        )


@loose_link_form
def link_frequencies_converged(
    link: FlexibleLink,
    stiffness: float,
    tip: TipLoad | None = None,
    *,
    n_elements: Sequence[int] = (16, 32, 64),
    n_modes: int = 6,
) -> MeshConvergence:
    """:func:`link_frequencies_fe` on refined meshes, Richardson-extrapolated.

    Parameters are those of :func:`link_frequencies_fe`; ``n_elements`` lists at
    least two element counts, each twice the previous.

    Returns
    -------
    MeshConvergence
    """
    counts = tuple(int(_count("n_elements", n, 1, 100_000)) for n in n_elements)
    if len(counts) < 2 or any(b != 2 * a for a, b in itertools.pairwise(counts)):
        raise ParameterError(
            "`n_elements` must list >= 2 element counts, each twice the previous; "
            f"got {counts}"
        )
    rows = [
        link_frequencies_fe(link, stiffness, tip, n_elements=n, n_modes=n_modes)
        for n in counts
    ]
    return MeshConvergence.from_meshes(counts, rows)
