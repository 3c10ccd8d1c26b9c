"""Linear time-periodic (LTP) systems: representation, monodromy, Floquet analysis, responses.

This subpackage knows nothing about insects; it is the generic core of ``periodic_flight``.
``import periodic_flight.ltp`` gives this module; calling it, ``periodic_flight.ltp(A, B, ...)``,
is the factory :func:`ltp` (the module is callable, so ``pf.ltp`` is both).
"""

import sys as _sys
import types as _types

from ._average import average as average
from ._bode_compare import bode_compare as bode_compare
from ._collocation import TransitionError as TransitionError
from ._floquet import FloquetDecomposition as FloquetDecomposition
from ._floquet import floquet as floquet
from ._floquet import floquet_exponents as floquet_exponents
from ._h2 import h2_norm as h2_norm
from ._harmonic_transfer import HarmonicTransferFunction as HarmonicTransferFunction
from ._harmonic_transfer import HarmonicTruncationWarning as HarmonicTruncationWarning
from ._harmonic_transfer import harmonic_transfer as harmonic_transfer
from ._hinf import hinf_norm as hinf_norm
from ._lift import lift as lift
from ._lyapunov_floquet import LyapunovFloquet as LyapunovFloquet
from ._lyapunov_floquet import lyapunov_floquet as lyapunov_floquet
from ._monodromy import SegmentFactors as SegmentFactors
from ._monodromy import monodromy as monodromy
from ._monodromy import segment_factors as segment_factors
from ._periodic_lqe import PeriodicLQE as PeriodicLQE
from ._periodic_lqe import periodic_lqe as periodic_lqe
from ._periodic_lqg import PeriodicLQG as PeriodicLQG
from ._periodic_lqg import periodic_lqg as periodic_lqg
from ._periodic_lqr import PeriodicLQR as PeriodicLQR
from ._periodic_lqr import periodic_lqr as periodic_lqr
from ._periodic_matrix import FourierMatrix as FourierMatrix
from ._periodic_matrix import FunctionMatrix as FunctionMatrix
from ._periodic_matrix import PeriodicMatrix as PeriodicMatrix
from ._periodic_matrix import SampledMatrix as SampledMatrix
from ._periodic_matrix import as_periodic_matrix as as_periodic_matrix
from ._periodic_schur import PeriodicSchur as PeriodicSchur
from ._periodic_schur import periodic_schur as periodic_schur
from ._piecewise import PiecewisePolynomialMatrix as PiecewisePolynomialMatrix
from ._plot import FloquetPlot as FloquetPlot
from ._response import forced_response as forced_response
from ._response import initial_response as initial_response
from ._step_response import impulse_response as impulse_response
from ._step_response import step_response as step_response
from ._system import LTPSimulationWarning as LTPSimulationWarning
from ._system import LTPSystem as LTPSystem
from ._system import ltp as ltp

__all__ = [
    "LTPSystem", "ltp", "PeriodicMatrix", "FunctionMatrix", "SampledMatrix", "FourierMatrix",
    "as_periodic_matrix", "monodromy", "segment_factors", "SegmentFactors", "floquet",
    "FloquetDecomposition", "floquet_exponents", "periodic_schur", "PeriodicSchur",
    "lyapunov_floquet", "LyapunovFloquet", "average", "forced_response", "initial_response",
    "FloquetPlot", "TransitionError",
    "harmonic_transfer", "HarmonicTransferFunction", "HarmonicTruncationWarning",
    "bode_compare", "lift", "periodic_lqr", "PeriodicLQR", "h2_norm",
    "PiecewisePolynomialMatrix", "periodic_lqe", "PeriodicLQE", "periodic_lqg", "PeriodicLQG",
    "hinf_norm", "step_response", "impulse_response", "LTPSimulationWarning",
]


class _CallableModule(_types.ModuleType):
    """The ltp module, callable as its factory: ``periodic_flight.ltp(...)`` is :func:`ltp`."""

    def __call__(self, *args, **kwargs):
        return ltp(*args, **kwargs)


_sys.modules[__name__].__class__ = _CallableModule
