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

Every kernel is ``@njit(cache=True)``; the plain NumPy version of each is its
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
from typing import Any, NamedTuple

import numpy as np

from flexarm._jit import njit, on_numba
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

    def _diagonal(self, first: int, count: int, val: int) -> FloatArray:
        """The diagonal (N,) of :meth:`_matrix`'s matrix, without the matrix."""
        out = np.zeros(self.n_q)
        start = int(self.ints[_COO]) + 2 * first
        rc = self.ints[start : start + 2 * count].reshape(count, 2)
        v0 = int(self.ints[val])
        on = rc[:, 0] == rc[:, 1]
        out[rc[on, 0]] = self.real[v0 : v0 + count][on]
        return out

    @property
    def stiffness_diag(self) -> FloatArray:
        """Diagonal of ``K`` [N/m], shape (N,), a new array; zero on the joint rows."""
        return self._diagonal(0, int(self.ints[_NNZ_K]), _KVAL)

    @property
    def damping_diag(self) -> FloatArray:
        """Diagonal of ``D`` [N s/m], shape (N,), a new array; zero on the joint
        rows."""
        return self._diagonal(int(self.ints[_NNZ_K]), int(self.ints[_NNZ_D]), _DVAL)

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


# ------------------------------------------------- the lean kernel's memory
# At 2 links x 2 modes a model evaluation is ~1000 operations: allocating the work
# table (malloc, free) and numba's reference counts of the arrays passed to the
# kernels (an atomic call per array per call and return) cost a quarter of it.
#: Largest work table [float64 entries] :func:`_work_table` puts on the stack
#: (256 KB: ``N`` up to ~170 coordinates); larger ones are allocated.
STACK_TABLE = 32768


def _work_table(rows: int, cols: int) -> FloatArray:
    """A zeroed float64 table (rows, cols); compiled: on the caller's stack.

    In compiled code the table lives in the stack frame of the function that calls
    this (inlined at numba IR level, so the frame is the caller's, never a callee's
    that returned) and has no reference count; it must not outlive that call, and
    the call must not sit in a loop (the stack would grow by one table per
    iteration). Callers keep ``rows * cols <= STACK_TABLE``. As Python: ``np.zeros``.
    """
    return np.zeros((rows, cols))


def _borrow(a: np.ndarray) -> np.ndarray:
    """``a`` itself; compiled: the same array without its reference count.

    Passing the result to a compiled kernel costs no atomic reference-count calls.
    Only for an array that stays alive for the whole use (an argument of the
    calling function, or an array held by one): numba may release ``a`` itself
    after its last use.
    """
    return a


def _block(T: FloatArray, o: int) -> FloatArray:
    """``T[o:, o:]``: ``A[i, j]`` is ``T[o + i, o + j]``; compiled: a view, no counts.

    Compiled, the view is C-ordered with ``T``'s row length (its shape is
    ``(rows - o, cols)``: only ``j < cols - o`` are ``T``'s entries) and has no
    reference count (``T`` must outlive it): indexing it costs what indexing ``T``
    does, where a NumPy-style slice would be a strided ``A``-layout view.
    """
    return T[o:, o:]


def _install_extensions() -> None:  # pragma: no cover - compiled
    """numba's compiled forms of :func:`_work_table`, :func:`_borrow` and
    :func:`_block`: registered when numba comes in (:func:`flexarm._jit.on_numba`),
    so that importing this module imports neither numba nor llvmlite."""
    from llvmlite import ir
    from numba.core import cgutils, types
    from numba.extending import intrinsic, overload

    @intrinsic
    def _stack_zeros(typingctx, rows, cols):  # pragma: no cover - compiled
        table = types.Array(types.float64, 2, "C")

        def codegen(context, builder, sig, args):
            r, c = args
            n = builder.mul(r, c)
            data = builder.alloca(context.get_value_type(types.float64), size=n)
            data.align = 64
            cgutils.memset(builder, data, builder.mul(n, ir.Constant(n.type, 8)), 0)
            out = context.make_array(table)(context, builder)
            item = context.get_constant(types.intp, 8)
            context.populate_array(
                out,
                data=data,
                shape=[r, c],
                strides=[builder.mul(c, item), item],
                itemsize=item,
                meminfo=None,
            )
            return out._getvalue()

        return table(types.intp, types.intp), codegen

    @intrinsic
    def _no_refcount(typingctx, a):  # pragma: no cover - compiled
        def codegen(context, builder, sig, args):
            out = context.make_array(sig.args[0])(context, builder, value=args[0])
            out.meminfo = cgutils.get_null_value(out.meminfo.type)
            return out._getvalue()

        return a(a), codegen

    @overload(_work_table, inline="always")
    def _ol_work_table(rows, cols):  # pragma: no cover - compiled
        return lambda rows, cols: _stack_zeros(rows, cols)

    @overload(_borrow, inline="always")
    def _ol_borrow(a):  # pragma: no cover - compiled
        return lambda a: _no_refcount(a)

    @intrinsic
    def _block_view(typingctx, T, o):  # pragma: no cover - compiled
        table = types.Array(types.float64, 2, "C")

        def codegen(context, builder, sig, args):
            t = context.make_array(sig.args[0])(context, builder, value=args[0])
            r, c = cgutils.unpack_tuple(builder, t.shape, 2)
            first = args[1]
            data = builder.gep(t.data, [builder.add(builder.mul(first, c), first)])
            out = context.make_array(table)(context, builder)
            item = context.get_constant(types.intp, 8)
            context.populate_array(
                out,
                data=data,
                shape=[builder.sub(r, first), c],
                strides=[builder.mul(c, item), item],
                itemsize=item,
                meminfo=None,
            )
            return out._getvalue()

        return table(T, types.intp), codegen

    @overload(_block, inline="always")
    def _ol_block(T, o):  # pragma: no cover - compiled
        return lambda T, o: _block_view(T, o)


on_numba(_install_extensions)


@njit(cache=True, inline="always")
def _modal_sum(rv, start, x, off, m):
    """``sum_j rv[start + j] x[off + j]`` over a link's ``m`` modes (``y_i(l_i)``)."""
    acc = 0.0
    for j in range(m):
        acc += rv[start + j] * x[off + j]
    return acc


#: Rows of the work table ``T`` (``N + ROWS``, N) of the kernels, after ``M``'s N rows:
#: ``h``, ``g``, the right side ``b``, then :func:`_assemble`'s per-column complex
#: quantities as real and imaginary rows: ``A = dr_i/dq`` (twice: link i's, and link
#: i+1's being built), ``L = (dW_i/dq) / W_i``, ``B = dW_i/dq``; on ``delta_i``
#: ``P + iP' = f_j = int dz_j``, ``Q + iQ' = gam_j = int conj(z) dz_j``, ``Z = int
#: conj(dz_j) zeta`` and ``F = W f_j, W gam_j``; ``GPHI = dPhi_i/dq``; ``GV = (G_i(x)
#: delta_i)_j`` at a node.
(_H, _G, _B, _AR, _AI, _AR2, _AI2, _LR, _LI, _BR, _BI, _PR, _PI, _QR, _QI) = range(15)
_ZR, _ZI, _F0R, _F0I, _F1R, _F1I, _GPHI, _GV = range(15, 23)
#: Rows of the work table beyond ``M``'s (``A`` twice: link i's and link i+1's).
ROWS = 23
#: All bits but the sign: ``k & _NN`` is ``k`` for the (non-negative) layout integers,
#: and tells LLVM so, which then drops numba's negative-index wraparound.
_NN = 0x7FFFFFFFFFFFFFFF

#: The options of the hot kernels: ``error_model="numpy"`` drops the zero-division
#: tests (IEEE results instead); ``reassoc``/``contract`` keep NaN and inf semantics.
_JIT: dict[str, Any] = {
    "cache": True,
    "error_model": "numpy",
    "fastmath": {"reassoc", "contract"},
}


@njit(cache=True, inline="always")
def _re4(T, ra, c, xr, xi, zr, zi):
    """``Re(conj(A_c) x + conj(B_c) z)`` of column ``c`` of the work table ``T``,
    ``A`` in rows ``ra``, ``ra + 1``."""
    N = T.shape[1]
    return T[ra, c] * xr + T[ra + 1, c] * xi + T[N + _BR, c] * zr + T[N + _BI, c] * zi


@njit(**_JIT)
def _assemble(q, qd, idx, rv, T, sel, want_h):
    """Add ``M`` (lower triangle only), ``h``, ``g`` into the work table ``T``.

    ``T`` (``N + ROWS``, N), zeroed by the caller: ``M`` is its first N rows, ``h``
    and ``g`` rows ``N + _H`` and ``N + _G`` (``h`` only if ``want_h``), the rest
    this function's workspace; ``idx``, ``rv`` are :class:`KernelParams`'s ``ints``
    and ``real``. ``sel`` (N,) bool: the joint angles ``k < n`` with ``sel[k]``
    False (held shafts) are skipped, their rows of ``M`` and entries of ``h`` and
    ``g`` left unassembled and their columns of ``M`` not valid (partial sums: what
    :func:`_solve_rows` does not read); all True gives the whole ``M``, ``h``,
    ``g``. Per link, the integrals of the module docstring: closed forms of the
    link's Gram block without foreshortening, node sums with it. Nothing is
    allocated and no array view is made (a view costs two reference-count calls,
    more than its arithmetic here).
    """
    n = idx[_N_LINKS] & _NN
    N = idx[_N_Q] & _NN
    rot = (idx[_FLAGS] & _ROTATION) != 0
    fs = (idx[_FLAGS] & _FORESHORTENING) != 0
    hr = N + _H
    gr_ = N + _G
    ar = 0j  # bias acceleration of r_i (qdd = 0)
    theta_sum = 0.0
    prod_e = 1.0 + 0j
    om = 0j  # Wdot_i / W_i
    extra = 0j  # d(om)/dt at qdd = 0 beyond om^2 (small-slope E only)
    grav = rv[_GRAVITY]
    for i in range(n):
        rec = _HEADER + _REC * i
        m = idx[rec] & _NN
        off = idx[rec + 1] & _NN
        blk = idx[rec + 2] & _NN
        tv = blk + _BLOCK_SCALARS  # tip_value (m), then tip_slope, base_slope
        ts = tv + m
        bs = ts + m
        tg = bs + m  # tip_gram (m, m)
        gb = tg + m * m  # Gram block (m + 2, m + 2)
        r = m + 2
        ra = N + (_AR2 if i & 1 else _AR)  # rows of A of link i, of link i+1
        rn = N + (_AR if i & 1 else _AR2)
        theta_sum += q[i]
        T[N + _LI, i] += 1.0
        om += 1j * qd[i]
        T[N + _GPHI, i] += 1.0
        W = complex(np.cos(theta_sum), np.sin(theta_sum)) * prod_e
        wr, wi = W.real, W.imag
        w2 = wr * wr + wi * wi
        b = W * (om * om + extra)
        om2 = 2.0 * om
        # dense columns of link i (where A and B live): theta_1..theta_i (those in
        # sel), then the nd columns delta_1..delta_(i-1), [n, off); delta_i: off + j
        nd = off - n
        # tip of the link: z(l), dz_j(l), zeta(l) = 2 om zdot(l) + zddot(l)
        L = rv[blk + _L]
        yl = 0.0
        ydl = 0.0
        sl = 0.0
        sdl = 0.0
        sddl = 0.0
        e = 0.0  # e_i = y_i'(l_i) and its rate
        ed = 0.0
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
            e += rv[ts + j] * q[off + j]
            ed += rv[ts + j] * qd[off + j]
            # A of link i+1 at delta_i: W dz_j(l_i) (not read in link i)
            T[rn, off + j] = -wr * gj - wi * rv[tv + j]
            T[rn + 1, off + j] = wr * rv[tv + j] - wi * gj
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
                    T[off + j, off + k] += w2 * rv[row + k]
                c1 += 1j * g0j * dj
                c2 += dj * phd
                T[N + _PR, off + j] = 0.0
                T[N + _PI, off + j] = g0j
                T[N + _QR, off + j] = phd
                T[N + _QI, off + j] = g1j
                Z0 += om2 * complex(0.0, g0j * ddj)
                Z1 += om2 * complex(dj * phdd, g1j * ddj)
                zj = om2 * phdd
                T[N + _ZR, off + j] = zj.real
                T[N + _ZI, off + j] = zj.imag
        else:  # node sums over the link (its hub and payload are nodes too)
            m0 = 0.0
            c1 = 0j
            c2 = 0.0
            Z0 = 0j
            Z1 = 0j
            for j in range(m):
                for row in (_PR, _PI, _QR, _QI, _ZR, _ZI):
                    T[N + row, off + j] = 0.0
            # the link's nodes: x (cnt,), rho w (cnt,), phi (cnt, m), G (cnt, m, m)
            cnt = idx[rec + 4] & _NN
            nx = idx[rec + 3] & _NN
            nw = nx + cnt
            nph = nw + cnt
            ngr = nph + m * cnt
            for gi in range(cnt):
                wgt = rv[nw + gi]
                ph0 = nph + gi * m
                gr0 = ngr + gi * m * m
                y = 0.0
                yd = 0.0
                s = 0.0
                sd = 0.0
                sdd = 0.0
                for j in range(m):
                    gj = 0.0
                    gdj = 0.0
                    for k in range(m):
                        gj += rv[gr0 + j * m + k] * q[off + k]
                        gdj += rv[gr0 + j * m + k] * qd[off + k]
                    T[N + _GV, off + j] = gj
                    y += rv[ph0 + j] * q[off + j]
                    yd += rv[ph0 + j] * qd[off + j]
                    s += q[off + j] * gj
                    sd += qd[off + j] * gj
                    sdd += qd[off + j] * gdj
                zr = rv[nx + gi] - 0.5 * s
                wz = wgt * complex(zr, -y)  # w conj(z)
                m0 += wgt
                c1 += wgt * complex(zr, y)
                c2 += wgt * (zr * zr + y * y)
                zeta = om2 * complex(-sd, yd) - sdd
                if want_h:
                    Z0 += wgt * zeta
                    Z1 += wz * zeta
                ww = w2 * wgt
                for j in range(m):
                    phj = rv[ph0 + j]
                    gj = T[N + _GV, off + j]
                    dzj = complex(-gj, phj)
                    fj = wgt * dzj
                    gamj = wz * dzj
                    T[N + _PR, off + j] += fj.real
                    T[N + _PI, off + j] += fj.imag
                    T[N + _QR, off + j] += gamj.real
                    T[N + _QI, off + j] += gamj.imag
                    if want_h:
                        zj = fj.conjugate() * zeta
                        T[N + _ZR, off + j] += zj.real
                        T[N + _ZI, off + j] += zj.imag
                    for k in range(j + 1):  # w2 int Re(conj(dz_j) dz_k)
                        T[off + j, off + k] += ww * (
                            phj * rv[ph0 + k] + gj * T[N + _GV, off + k]
                        )
        jh = rv[blk + _HUB_INERTIA]
        jhr = jh + rv[blk + _ROTOR_INERTIA]
        if want_h:
            ia0 = m0 * ar + b * c1 + W * Z0  # int a
            ia1 = c1.conjugate() * ar + b * c2 + W * Z1  # int conj(z) a
        else:
            ia0 = 0j
            ia1 = 0j
        i0r, i0i, i1r, i1i = ia0.real, ia0.imag, ia1.real, ia1.imag
        s_e = 1.0
        if rot:  # E_i = exp(i e_i): L_(i+1) = L_i + i de_i/dq
            lr, li = 0.0, 1.0
        else:  # E_i = 1 + i e_i: L_(i+1) = L_i + i de_i/dq / E_i
            s_e = 1.0 / (1.0 + e * e)
            lr, li = e * s_e, s_e
        # the columns delta_i: W f_j, W gam_j (F rows, for the cross block), the hub
        # inertia's own block, h, g, and the frame quantities of link i+1
        Wc = W.conjugate()
        for j in range(m):
            cj = off + j
            f0 = W * complex(T[N + _PR, cj], T[N + _PI, cj])
            f1 = W * complex(T[N + _QR, cj], T[N + _QI, cj])
            T[N + _F0R, cj] = f0.real
            T[N + _F0I, cj] = f0.imag
            T[N + _F1R, cj] = f1.real
            T[N + _F1I, cj] = f1.imag
            if jh != 0.0:  # alpha_i0 = Phi_i + y_i'(0) also turns with delta_i
                bj = jh * rv[bs + j]
                for k in range(j + 1):
                    T[cj, off + k] += bj * rv[bs + k]
            if want_h:
                iaj = (
                    complex(T[N + _PR, cj], -T[N + _PI, cj]) * ar
                    + b * complex(T[N + _QR, cj], -T[N + _QI, cj])
                    + W * complex(T[N + _ZR, cj], T[N + _ZI, cj])
                )
                T[hr, cj] += (Wc * iaj).real
            T[gr_, cj] += grav * (wr * T[N + _PI, cj] + wi * T[N + _PR, cj])
            T[N + _LR, cj] += rv[ts + j] * lr
            T[N + _LI, cj] += rv[ts + j] * li
            T[N + _GPHI, cj] += rv[ts + j]
        # one pass over the dense columns c (theta_1..theta_i in sel, then delta_1..
        # delta_(i-1)): B, P, Q at c; row c of the dense block, columns ca <= c,
        # Re(conj(A_ca) P_c + conj(B_ca) Q_c); the cross block's column c
        # Re(conj(A_c) W f_j + conj(B_c) W gam_j); h and g at c; A_c of link i+1
        # (r_(i+1) = p_i(l_i)) into the other rows of A
        c1r, c1i = c1.real, c1.imag
        zlr, zli = zl.real, zl.imag
        for a in range(i + 1 + nd):
            c = a if a <= i else n + (a - i - 1)
            if not sel[c]:
                continue
            Ar, Ai = T[ra, c], T[ra + 1, c]
            Br = wr * T[N + _LR, c] - wi * T[N + _LI, c]
            Bi = wr * T[N + _LI, c] + wi * T[N + _LR, c]
            T[N + _BR, c] = Br
            T[N + _BI, c] = Bi
            xr = m0 * Ar + c1r * Br - c1i * Bi
            xi = m0 * Ai + c1r * Bi + c1i * Br
            yr = c1r * Ar + c1i * Ai + c2 * Br
            yi = c1r * Ai - c1i * Ar + c2 * Bi
            gc = T[N + _GPHI, c]
            gp = jhr * gc
            # row c up to the diagonal in one contiguous loop: the joints outboard
            # of link i (columns i+1..n-1) add exact zeros (their A, B, GPHI rows
            # are still zero), held joints' columns get partial sums (not read)
            for ca in range(c + 1):
                T[c, ca] += _re4(T, ra, ca, xr, xi, yr, yi) + gp * T[N + _GPHI, ca]
            for j in range(m):
                cj = off + j
                if jh != 0.0:  # alpha_i0 = Phi_i + y_i'(0) also turns with delta_i
                    T[cj, c] += jh * rv[bs + j] * gc
                T[cj, c] += (
                    Ar * T[N + _F0R, cj]
                    + Ai * T[N + _F0I, cj]
                    + Br * T[N + _F1R, cj]
                    + Bi * T[N + _F1I, cj]
                )
            T[hr, c] += Ar * i0r + Ai * i0i + Br * i1r + Bi * i1i
            T[gr_, c] += grav * xi
            T[rn, c] = Ar + zlr * Br - zli * Bi
            T[rn + 1, c] = Ai + zlr * Bi + zli * Br
        if want_h:
            ar = ar + b * zl + W * zetal
        if rot:
            E = complex(np.cos(e), np.sin(e))
            om += 1j * ed
        else:
            E = complex(1.0, e)
            inv_e = complex(s_e, -e * s_e)  # 1 / E
            om += ed * complex(lr, li)
            extra += ed * ed * inv_e * inv_e
        prod_e *= E
    # payload inertia on alpha_p = Phi_n + y_n'(l_n) (gphi now includes e_n)
    jp = rv[_PAYLOAD_INERTIA]
    if jp != 0.0:
        for a in range(N):
            ga = jp * T[N + _GPHI, a]
            for bb in range(a + 1):
                T[a, bb] += ga * T[N + _GPHI, bb]


@njit(cache=True)
def _mirror(M):
    """Copy the lower triangle of ``M`` (N, N) into the upper one, in place."""
    N = M.shape[0]
    for a in range(N):
        for bb in range(a + 1, N):
            M[a, bb] = M[bb, a]


@njit(**_JIT)
def _forces_rows(q, qd, u, idx, rv, T):
    """``b = Q u - h - D qd - K q - g`` (N,): the right side of ``M qdd = ...``.

    From and into rows of the work table ``T`` (:func:`_assemble`): ``h``, ``g``
    (rows ``N + _H``, ``N + _G``) to ``b`` (row ``N + _B``). ``u`` (n,) acts on the
    joint angles, the first ``n`` coordinates (shorter: on the first ``len(u)``);
    ``K`` and ``D`` are any matrices (their non-zeros in ``idx``, ``rv``).
    """
    N = q.shape[0]
    br = N + _B
    for k in range(N):
        T[br, k] = -T[N + _H, k] - T[N + _G, k]
    for k in range(u.shape[0]):
        T[br, k] += u[k]
    nk = idx[_NNZ_K] & _NN
    coo = idx[_COO] & _NN
    kv = idx[_KVAL] & _NN
    for e in range(nk):
        T[br, idx[coo + 2 * e] & _NN] -= rv[kv + e] * q[idx[coo + 2 * e + 1] & _NN]
    coo += 2 * nk
    dv = idx[_DVAL] & _NN
    for e in range(idx[_NNZ_D] & _NN):
        T[br, idx[coo + 2 * e] & _NN] -= rv[dv + e] * qd[idx[coo + 2 * e + 1] & _NN]


@njit(cache=True)
def _applied_forces(q, qd, u, h, g, params):
    """:func:`_forces_rows` of separate ``h``, ``g`` (N,), into a new array (N,)."""
    N = q.shape[0]
    T = np.empty((N + _B + 1, N))
    _applied_forces_into(q, qd, u, h, g, params, T)
    return T[N + _B].copy()


@njit(cache=True)
def _applied_forces_into(q, qd, u, h, g, params, T):
    """``Q u - h - D qd - K q - g`` (:func:`_forces_rows`) of separate ``h``, ``g``
    (N,) into the row ``N + _B`` of the work table ``T`` (at least ``N + _B + 1``
    rows, N; its rows ``N + _H``, ``N + _G`` overwritten with ``h``, ``g``)."""
    N = q.shape[0]
    for k in range(N):
        T[N + _H, k] = h[k]
        T[N + _G, k] = g[k]
    _forces_rows(q, qd, u, params.ints, params.real, T)


@njit(**_JIT)
def _solve_rows(T, free, out):
    """``out = qdd`` with ``M_ff qdd_f = b_f`` and ``qdd = 0`` on held coordinates.

    ``M`` is the first N rows of ``T`` (``N + _B + 1`` or more rows, N), the right
    side ``b`` its row ``N + _B`` (:func:`_assemble`, :func:`_forces_rows`). Held
    coordinates (``free[k]`` False) are constraints: their rows and columns leave
    the system. Only the lower triangle of the free rows and columns of ``M`` is
    read. When the free coordinates are a tail ``[k0, N)`` of ``q`` (all free, or
    every shaft held: the joint angles come first) their block is factorised where
    it is; otherwise they are gathered in place into the leading ``nf x nf`` block.
    ``M_ff = L L^T`` (Cholesky by dot products along rows, two rows at a time, the
    reciprocal of ``L_jj`` kept on the diagonal); ``T`` is overwritten, nothing is
    allocated. All NaN if ``M_ff`` is not positive definite.
    """
    N = T.shape[1]
    br = N + _B
    k0 = N  # the free tail [k0, N)
    while k0 > 0 and free[k0 - 1]:
        k0 -= 1
    nf = N - k0
    for k in range(k0):
        if free[k]:
            nf += 1
    o = k0  # M_ff is the block [o, o + nf) of T
    if nf > N - k0:
        o = 0
        s = 0
        for k in range(N):
            if free[k]:
                T[br, s] = T[br, k]
                s += 1
        # entry (r, c), c <= r, goes to (s, t) with s <= r, t <= c: earlier in the
        # row-major order, and sources are read in that order, so none is
        # overwritten before it is read. The free tail [k0, N) (the modal
        # coordinates of held shafts) is copied without tests.
        s = 0
        for r in range(N):
            if free[r]:
                t = 0
                for c in range(min(r + 1, k0)):
                    if free[c]:
                        T[s, t] = T[r, c]
                        t += 1
                for c in range(r + 1 - min(r + 1, k0)):
                    T[s, t + c] = T[r, k0 + c]
                s += 1
    A = _block(T, o)  # A[i, j] = T[o + i, o + j]
    ba = br - o
    # one exit (no early return): numba then keeps no references to the arguments
    pd = True
    for j in range(nf):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            pd = False
            break
        inv = 1.0 / np.sqrt(d)
        A[j, j] = inv
        i = j + 1
        while i + 1 < nf:  # two rows at once: independent dot products
            v0 = A[i, j]
            v1 = A[i + 1, j]
            for k in range(j):
                v0 -= A[i, k] * A[j, k]
                v1 -= A[i + 1, k] * A[j, k]
            A[i, j] = v0 * inv
            A[i + 1, j] = v1 * inv
            i += 2
        if i < nf:
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v * inv
    if pd:
        for i in range(nf):  # L y = b
            v = A[ba, i]
            for k in range(i):
                v -= A[i, k] * A[ba, k]
            A[ba, i] = v * A[i, i]
        for i in range(nf - 1, -1, -1):  # L^T x = y, by columns of L^T (rows of L)
            x = A[ba, i] * A[i, i]
            A[ba, i] = x
            for k in range(i):
                A[ba, k] -= A[i, k] * x
    s = nf - 1
    for k in range(N - 1, -1, -1):
        if not pd:
            out[k] = np.nan
        elif free[k]:
            out[k] = A[ba, s]
            s -= 1
        else:
            out[k] = 0.0
