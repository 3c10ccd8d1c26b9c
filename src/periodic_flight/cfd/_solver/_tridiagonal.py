r"""Batched tridiagonal and cyclic tridiagonal solves (LAPACK ``pttrs``, ``gttrs``).

Lines of equal length n are stacked into one block-diagonal tridiagonal matrix so that one
LAPACK call solves all of them; a cyclic (periodic) line A = B + u vᵀ is reduced to two solves
with B by the Sherman–Morrison formula x = y − (vᵀy)/(1 + vᵀq) q, By = r, Bq = u.

Symmetrisation: the lines met in the solver have equal coefficients left and right in each row
(ADI operators 1 − b_k δ², b_k varying along the line). Scaling row k by s_k = −1/a_k, with
a_k its off-diagonal coefficient, gives the symmetric matrix with off-diagonal −1 and diagonal
s_k d_k,

.. math::

    s_k (a_k x_{k-1} + d_k x_k + a_k x_{k+1}) = s_k r_k
    \;\Longleftrightarrow\;
    -x_{k-1} + s_k d_k\, x_k - x_{k+1} = s_k r_k ,

which, when positive definite (diagonally dominant, as here), is factored as L D Lᵀ without
pivoting (``pttrf``); its solve (``pttrs``) is about four times faster than the pivoted LU
solve (``gttrs``), the cost of one more multiply of the right-hand side. Other lines fall back
to ``gttrf``/``gttrs``.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

__all__ = ["factor_lines", "solve_lines", "factor_cyclic", "solve_cyclic"]


def _symmetric_scale(sub: np.ndarray, diag: np.ndarray, sup: np.ndarray):
    """Row scales s with s_k·sub_k = s_k·sup_k = −1 inside the lines, or None if there are none."""
    n = diag.shape[1]
    if n < 2:
        return None
    off = np.concatenate([sup[:, :-1], sub[:, -1:]], axis=1)  # coefficient of each row
    if not (np.all(sub[:, 1:-1] == sup[:, 1:-1]) and np.all(off != 0.0)):
        return None
    scale = -1.0 / off
    if not np.all(scale * diag > 0.0):
        return None
    return scale


def factor_lines(sub: np.ndarray, diag: np.ndarray, sup: np.ndarray) -> tuple:
    """Factor L independent tridiagonal systems of size n (arrays of shape (L, n)).

    ``sub[l, k]`` multiplies unknown k−1 in row k (``sub[:, 0]`` ignored), ``sup[l, k]``
    unknown k+1 in row k (``sup[:, -1]`` ignored).

    Returns an opaque factorisation for :func:`solve_lines`: the symmetric L D Lᵀ one of the
    row-scaled lines where they symmetrise to a positive-definite matrix (module docstring),
    else the pivoted LU one.
    """
    L, n = diag.shape
    sub = np.asarray(sub, dtype=float)
    sup = np.asarray(sup, dtype=float)
    diag = np.asarray(diag, dtype=float)
    scale = _symmetric_scale(sub, diag, sup)
    if scale is not None:
        e = -np.ones((L, n))
        e[:, -1] = 0.0  # no coupling between consecutive lines
        d_f, e_f, info = lapack.dpttrf((scale * diag).ravel(), e.ravel()[:-1])
        if info == 0:
            return ("pt", d_f, e_f, np.ascontiguousarray(scale), L, n)
    dl = np.array(sub, dtype=float)
    dl[:, 0] = 0.0
    du = np.array(sup, dtype=float)
    du[:, -1] = 0.0
    dl_f, d_f, du_f, du2_f, ipiv, info = lapack.dgttrf(
        dl.ravel()[1:], np.ascontiguousarray(diag, dtype=float).ravel(), du.ravel()[:-1]
    )
    if info != 0:
        raise np.linalg.LinAlgError("singular tridiagonal system")
    return ("gt", (dl_f, d_f, du_f, du2_f, ipiv), None, None, L, n)


def solve_lines(fac: tuple, rhs: np.ndarray) -> np.ndarray:
    """Solve the factored systems for ``rhs`` of shape (L, n) (real); return shape (L, n)."""
    kind, a, b, scale, L, n = fac
    if kind == "pt":
        x, info = lapack.dpttrs(a, b, (rhs * scale).reshape(L * n, 1), overwrite_b=1)
    else:
        x, info = lapack.dgttrs(*a, rhs.reshape(L * n, 1))
    return x.reshape(L, n)


def factor_cyclic(sub: np.ndarray, diag: np.ndarray, sup: np.ndarray) -> tuple:
    """Factor L cyclic tridiagonal systems of size n (arrays of shape (L, n)).

    ``sub[:, 0]`` and ``sup[:, -1]`` are the corner entries coupling the first and last
    unknowns.
    """
    a0 = sub[:, 0]
    bn = sup[:, -1]
    gamma = -diag[:, 0]
    d = np.array(diag, dtype=float)
    d[:, 0] -= gamma
    d[:, -1] -= a0 * bn / gamma
    fac = factor_lines(sub, d, sup)
    u = np.zeros_like(d)
    u[:, 0] = gamma
    u[:, -1] = bn
    q = solve_lines(fac, u)
    v_last = a0 / gamma
    denom = 1.0 + q[:, 0] + v_last * q[:, -1]
    return (fac, q, (v_last / denom)[:, None], (1.0 / denom)[:, None])


def solve_cyclic(cfac: tuple, rhs: np.ndarray) -> np.ndarray:
    """Solve factored cyclic systems for ``rhs`` of shape (L, n)."""
    fac, q, v_over, inv_denom = cfac
    y = solve_lines(fac, rhs)
    coef = y[:, :1] * inv_denom + y[:, -1:] * v_over
    y -= coef * q
    return y
