r"""Bode comparison of an averaged LTI model with the LTP model it averages.

The averaged model :math:`\bar G(s) = \bar C(sI - \bar A)^{-1}\bar B + \bar D` answers an
input at ω only at ω. The LTP model answers it at ω through the fundamental
:math:`\hat G_{0,0}(j\omega)` and at :math:`\omega + k\omega_p` through the sidebands
:math:`\hat G_{k,0}(j\omega)` of its harmonic transfer function (convention of
:mod:`._harmonic_transfer`). Where the two disagree — near :math:`\omega_p/2` and its
multiples, the parametric resonances, and wherever the sidebands are not small — the
averaged model is not to be trusted.
"""

from __future__ import annotations

import control
import numpy as np

__all__ = ["bode_compare"]


def bode_compare(ltp, lti=None, omega=None, *, sidebands: int = 1, method: str = "floquet",
                 htf=None, **kwargs):
    r"""Bode plot of an averaged LTI model against the LTP fundamental and sidebands.

    Parameters
    ----------
    ltp : LTPSystem
        The periodic model (pumping frequency :math:`\omega_p = 2\pi/T`).
    lti : control.StateSpace or control.TransferFunction, optional
        The LTI model to compare; default :func:`periodic_flight.average` of ``ltp``. Must
        have the same numbers of inputs and outputs.
    omega : array_like, optional
        Input frequencies; default 600 points from :math:`\omega_p/100` to
        :math:`20\,\omega_p`, logarithmically spaced.
    sidebands : int, default 1
        Draw :math:`\hat G_{k,0}` for :math:`0 < |k| \le` ``sidebands`` (0: the fundamental only).
    method : {"floquet", "toeplitz"}
        Passed to :func:`harmonic_transfer`.
    htf : HarmonicTransfer, optional
        A harmonic transfer function of ``ltp`` already computed (with at least
        ``sidebands`` harmonics); its frequencies replace ``omega``.
    **kwargs
        Passed to :func:`control.bode_plot` (e.g. ``dB=True``, ``title=...``).

    Returns
    -------
    control.ControlPlot
        The handles (``figure``, ``axes``, ``lines``), as :func:`control.bode_plot` returns
        them; the traces are in the order averaged LTI, :math:`\hat G_{0,0}`,
        :math:`\hat G_{+1,0}`, :math:`\hat G_{-1,0}`, ...

    Raises
    ------
    ValueError
        ``lti`` with other numbers of inputs or outputs, or ``sidebands`` < 0.

    Notes
    -----
    The horizontal axis is the *input* frequency ω for every trace; the sideband
    :math:`\hat G_{k,0}(j\omega)` is the output at :math:`\omega + k\omega_p` per unit input
    at ω.

    Examples
    --------
    >>> import numpy as np
    >>> import periodic_flight as pf
    >>> from periodic_flight.ltp import bode_compare
    >>> sys = pf.ltp(lambda t: [[0, 1], [-(1 + 0.5 * np.cos(2 * t)), -0.2]], [[0], [1]],
    ...              [[1, 0]], period=np.pi)
    >>> cplt = bode_compare(sys, omega=np.logspace(-1, 1, 50))
    >>> cplt.lines.shape, len(cplt.lines[0, 0])
    ((2, 1), 4)
    """
    from ._average import average
    from ._harmonic_transfer import _check_nonneg_int, _check_omega, harmonic_transfer
    from ._system import LTPSystem

    if not isinstance(ltp, LTPSystem):
        raise TypeError(f"ltp: expected an LTPSystem, got {type(ltp).__name__}")
    k = _check_nonneg_int(sidebands, "sidebands")
    if lti is None:
        lti = average(ltp)
    if (lti.ninputs, lti.noutputs) != (ltp.ninputs, ltp.noutputs):
        raise ValueError(
            f"lti: has {lti.ninputs} inputs and {lti.noutputs} outputs, the LTP model "
            f"{ltp.ninputs} and {ltp.noutputs}; compare models of the same plant"
        )
    wp = 2 * np.pi / ltp.period
    if omega is None:
        omega = np.logspace(np.log10(wp / 100), np.log10(20 * wp), 600)
    if htf is None:
        omega = _check_omega(omega)
        H = harmonic_transfer(ltp, omega, harmonics=k, method=method)
    else:
        if htf.harmonics < k:
            raise ValueError(f"htf: has {htf.harmonics} harmonics, sidebands={k} needs "
                             f"at least {k}")
        H, omega = htf, np.asarray(htf.omega)
    order = [0] + [s * i for i in range(1, k + 1) for s in (1, -1)]
    data = [control.frequency_response(lti, omega)] + [H.element(n, 0) for n in order]
    labels = ["averaged LTI", r"LTP $\hat G_{0,0}$"] + [
        rf"sideband $\hat G_{{{n:+d},0}}$ (out at $\omega {'+' if n > 0 else '-'} "
        rf"{abs(n) if abs(n) > 1 else ''}\omega_p$)" for n in order[1:]]
    kwargs.setdefault("title", f"Averaged LTI vs LTP harmonic transfer ({ltp.name}, "
                               f"ω_p = {wp:.4g} rad/s)")
    if lti.ninputs == lti.noutputs == 1 or "label" in kwargs:
        kwargs.setdefault("label", labels)
        return control.bode_plot(data, **kwargs)
    # python-control 0.10 indexes MIMO line labels inconsistently: name the traces afterwards
    cplt = control.bode_plot(data, **kwargs)
    for cell in np.ravel(cplt.lines):
        for line, text in zip(cell, labels):
            line.set_label(text)
    cplt.axes[0, -1].legend(fontsize="small", loc="best")
    return cplt
