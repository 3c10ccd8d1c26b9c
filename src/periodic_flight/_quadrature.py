r"""Cycle means over one wingbeat: every quadrature rule of the package, in one place.

Time is the phase t/T in [0, 1]; a rule is nodes ``t`` and weights ``w`` with
``∫₀¹ g dt ≈ Σ w_i g(t_i)``. The loads of a flapping wing are smooth between the kinematics'
own kinks (stroke reversals t = 0, ½ and the ends of the flips, flight-model §4), so every rule
splits there:

* :func:`gauss_pieces` — composite Gauss–Legendre on given panel ends (exact for polynomials
  of degree 2n − 1 per panel); :func:`wingbeat_rule` — one panel per kinematic phase;
* :func:`graded_rule` — panels graded geometrically towards the stroke reversals, for loads at
  the fixed point (the body at rest), whose sharp features all sit there;
* :func:`adaptive_mean` — panels bisected until the 8- and 16-node rules agree, for features
  whose place is not known;
* :func:`uniform_phase`, :func:`periodic_mean`, :func:`closed_mean` — samples: the open uniform
  grid of numeric runs, the periodic trapezoidal rule on open samples, the trapezoidal rule on
  a closed grid ``t₀ … t₀ + 1``.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial.legendre import leggauss

__all__ = ["adaptive_mean", "closed_mean", "gauss_pieces", "graded_rule", "periodic_mean",
           "uniform_phase", "wingbeat_rule"]

#: Grading of :func:`graded_rule`: panel ends t_r ± w₀ σᵏ (k < levels) at each reversal t_r,
#: down to 0.02 · 0.25¹⁴ ≈ 7e-11 wingbeats, below the time scale ε / |dv/dt| of the
#: quasi-steady speed floor; 12 nodes per panel.
GRADING = {"width": 0.02, "ratio": 0.25, "levels": 15, "nodes": 12}


def gauss_pieces(edges, nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss–Legendre rule with ``nodes`` nodes on each panel ``[edges[i], edges[i+1]]``.

    Returns
    -------
    t, w : (len(edges) - 1) * nodes ndarray
        Nodes (panel by panel, increasing) and weights.
    """
    edges = np.asarray(edges, dtype=float)
    xi, wi = leggauss(int(nodes))
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    t = (mid[:, None] + half[:, None] * xi[None, :]).ravel()
    w = (half[:, None] * wi[None, :]).ravel()
    return t, w


def wingbeat_rule(rotation_duration: float, nodes: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss–Legendre over one wingbeat, one panel per kinematic phase.

    Panel ends: the flips' starts and ends t = ±Δt_r/2, ½ ± Δt_r/2 and the stroke reversals
    t = 0, ½ (flight-model §4), where the loads are not smooth.

    Parameters
    ----------
    rotation_duration : float
        Δt_r, the flip duration as a fraction of the wingbeat.
    nodes : int
        Nodes per panel (6 panels).

    Returns
    -------
    t, w : (6 nodes,) ndarray
    """
    h = 0.5 * rotation_duration
    return gauss_pieces([0.0, h, 0.5 - h, 0.5, 0.5 + h, 1.0 - h, 1.0], nodes)


def graded_rule(breakpoints=(), reversals=(0.0, 0.5)) -> tuple[np.ndarray, np.ndarray]:
    r"""Composite Gauss–Legendre graded geometrically towards the stroke reversals.

    Parameters
    ----------
    breakpoints : sequence of float
        Further panel ends in [0, 1) (the kinks of the kinematics, of the loads).
    reversals : sequence of float
        Times in [0, 1) towards which the panels are graded (and 1).

    Returns
    -------
    t, w : (n,) ndarray
        Nodes in [0, 1] and weights.

    Notes
    -----
    Panels: 16 uniform, split at ``breakpoints`` and at ``t_r ± w₀ σᵏ``, k = 0 … K−1, next to
    each reversal t_r and at 1 (w₀ = 0.02, σ = ¼, K = 15, :data:`GRADING`); 12 nodes each
    (exact for polynomials of degree 23 per panel). A geometric mesh resolves a feature of any
    width down to the smallest panel at a cost logarithmic in its width. With the body at rest
    every blade element's velocity ``r φ̇ (n × x_w)`` vanishes exactly at the reversals, so the
    sharp features of the quasi-steady loads (the speed floor ε, the smoothed lift sign) all sit
    there. Measured for the quasi-steady dronefly hover: the cycle-mean derivatives agree with
    :func:`adaptive_mean` (relative 1e-9) to 4e-14 of the largest entry and 1e-10 relative
    entry by entry, with 960 nodes instead of ~15 000.

    Examples
    --------
    >>> import numpy as np
    >>> t, w = graded_rule((0.15, 0.35, 0.65, 0.85))
    >>> eps = 1e-8                        # |t - ½| smoothed on the scale ε
    >>> exact = 0.5 * np.hypot(0.5, eps) + eps**2 * np.arcsinh(0.5 / eps)
    >>> bool(abs(w @ np.hypot(t - 0.5, eps) / exact - 1) < 1e-13)
    True
    """
    g = GRADING
    steps = g["width"] * g["ratio"] ** np.arange(g["levels"])
    graded = [r + s * steps for r in tuple(reversals) + (1.0,) for s in (-1.0, 1.0)]
    edges = np.concatenate([np.linspace(0.0, 1.0, 17), np.mod(breakpoints, 1.0), *graded])
    edges = np.unique(edges[(edges >= 0.0) & (edges <= 1.0)])
    return gauss_pieces(edges, g["nodes"])


def adaptive_mean(evaluate, shape, breakpoints=(), *, rtol: float = 1e-9) -> np.ndarray:
    """Cycle mean ∫₀¹ M(t) dt of an array-valued M by adaptive Gauss–Legendre quadrature.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(t)`` for an array of times (p, k) returns (p, k, *shape).
    shape : tuple of int
        Shape of M(t).
    breakpoints : sequence of float
        Panel ends in (0, 1) besides the 16 uniform panels.
    rtol : float
        Panels (split at the breakpoints) are bisected until the 8- and 16-node rules agree
        to ``rtol`` times the largest cycle mean of ``|M_ij|`` times the panel's width.

    Returns
    -------
    ndarray of ``shape``

    Notes
    -----
    All panels of a level are evaluated in one call. Along the hover orbit the quasi-steady
    loads have sharp features next to the stroke reversals (a blade element's velocity passing
    close to zero) that a fixed composite rule resolves only to about 1e-4; this one reaches a
    relative ~1e-11.
    """
    shape = tuple(shape)
    edges = np.unique(np.concatenate([np.linspace(0.0, 1.0, 17), [
        b for b in tuple(breakpoints) if 0.0 < b < 1.0]]))
    panels = np.column_stack([edges[:-1], edges[1:]])
    (c8, b8), (c16, b16) = (leggauss(k) for k in (8, 16))
    total = np.zeros(shape)
    scale = None
    for _ in range(60):
        h = panels[:, 1] - panels[:, 0]
        mid = 0.5 * (panels[:, 0] + panels[:, 1])
        nodes = np.concatenate([c8, c16])
        values = evaluate(mid[:, None] + 0.5 * h[:, None] * nodes[None, :])
        w8 = 0.5 * h[:, None] * b8[None, :]
        w16 = 0.5 * h[:, None] * b16[None, :]
        i8 = np.einsum("pk,pkij->pij", w8, values[:, :8])
        i16 = np.einsum("pk,pkij->pij", w16, values[:, 8:])
        if scale is None:  # the largest cycle mean of |M_ij|
            scale = max(float(np.einsum("pk,pkij->ij", w16, np.abs(values[:, 8:])).max()),
                        1e-300)
        err = np.abs(i16 - i8).reshape(len(h), -1).max(axis=1)
        done = (err <= rtol * scale * h) | (h < 1e-9) | (len(h) > 4096)
        total += i16[done].sum(axis=0)
        if done.all():
            return total
        rest = panels[~done]
        middle = 0.5 * (rest[:, 0] + rest[:, 1])
        panels = np.concatenate([np.column_stack([rest[:, 0], middle]),
                                 np.column_stack([middle, rest[:, 1]])])
    return total + i16[~done].sum(axis=0)


def uniform_phase(samples: int, minimum: int = 8) -> np.ndarray:
    """``k / n``, k = 0 … n−1: the open uniform grid over one wingbeat (n ≥ ``minimum``)."""
    n = int(samples)
    if n != samples or n < minimum:
        raise ValueError(f"samples={samples!r}: use a whole number of at least {minimum} "
                         "samples per wingbeat")
    return np.arange(n) / n


def periodic_mean(phase, values) -> np.ndarray:
    """Cycle mean of periodic samples by the trapezoidal rule, closing the period.

    Parameters
    ----------
    phase : (n,) array_like
        Phases in [0, 1), any order.
    values : (n, ...) array_like
        Samples at ``phase``.
    """
    phase, values = np.asarray(phase, dtype=float), np.asarray(values)
    order = np.argsort(phase)
    ph = np.concatenate([phase[order], [phase[order[0]] + 1.0]])
    vals = np.concatenate([values[order], values[order[:1]]])
    weights = np.diff(ph).reshape((-1,) + (1,) * (vals.ndim - 1))
    return np.sum(0.5 * (vals[1:] + vals[:-1]) * weights, axis=0)


def closed_mean(t, values, axis: int = -1) -> np.ndarray:
    """Mean over a closed grid ``t[0] … t[-1]`` (one period) by the trapezoidal rule."""
    t = np.asarray(t, dtype=float)
    return np.trapezoid(values, t, axis=axis) / (t[-1] - t[0])
