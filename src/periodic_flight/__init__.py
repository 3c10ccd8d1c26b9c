"""periodic_flight: linear time-periodic systems for python-control, and insect flight.

The generic LTP tools live in :mod:`periodic_flight.ltp` and are re-exported here (``pf.ltp`` is
that module, callable as the factory :func:`periodic_flight.ltp.ltp`); the
insect-flight model in :mod:`periodic_flight.flight`, the aerodynamic models in
:mod:`periodic_flight.aero`, the compact flow solver in :mod:`periodic_flight.cfd` and the
periodic-orbit solver in :mod:`periodic_flight.shooting`.
"""

from . import aero as aero
from . import cfd as cfd
from . import flight as flight
from . import ltp as ltp
from . import shooting as shooting
from ._errors import UserInputError as UserInputError
from .ltp import FloquetDecomposition as FloquetDecomposition
from .ltp import FourierMatrix as FourierMatrix
from .ltp import FunctionMatrix as FunctionMatrix
from .ltp import HarmonicTransferFunction as HarmonicTransferFunction
from .ltp import HarmonicTruncationWarning as HarmonicTruncationWarning
from .ltp import LTPSimulationWarning as LTPSimulationWarning
from .ltp import LTPSystem as LTPSystem
from .ltp import LyapunovFloquet as LyapunovFloquet
from .ltp import PeriodicLQE as PeriodicLQE
from .ltp import PeriodicLQG as PeriodicLQG
from .ltp import PeriodicLQR as PeriodicLQR
from .ltp import PeriodicMatrix as PeriodicMatrix
from .ltp import PiecewisePolynomialMatrix as PiecewisePolynomialMatrix
from .ltp import SampledMatrix as SampledMatrix
from .ltp import average as average
from .ltp import bode_compare as bode_compare
from .ltp import floquet as floquet
from .ltp import floquet_exponents as floquet_exponents
from .ltp import forced_response as forced_response
from .ltp import h2_norm as h2_norm
from .ltp import harmonic_transfer as harmonic_transfer
from .ltp import hinf_norm as hinf_norm
from .ltp import impulse_response as impulse_response
from .ltp import initial_response as initial_response
from .ltp import lift as lift
from .ltp import lyapunov_floquet as lyapunov_floquet
from .ltp import monodromy as monodromy
from .ltp import periodic_lqe as periodic_lqe
from .ltp import periodic_lqg as periodic_lqg
from .ltp import periodic_lqr as periodic_lqr
from .ltp import step_response as step_response
from .shooting import OrbitBranch as OrbitBranch
from .shooting import PeriodicOrbit as PeriodicOrbit
from .shooting import PeriodicOrbitProblem as PeriodicOrbitProblem
from .shooting import ShootingError as ShootingError
from .shooting import continue_periodic_orbit as continue_periodic_orbit
from .shooting import find_periodic_orbit as find_periodic_orbit

__version__ = "0.1.0.dev0"

__all__ = [
    "LTPSystem", "ltp", "PeriodicMatrix", "FunctionMatrix", "SampledMatrix", "FourierMatrix",
    "monodromy", "floquet", "FloquetDecomposition", "floquet_exponents", "lyapunov_floquet",
    "LyapunovFloquet", "average", "forced_response", "initial_response",
    "find_periodic_orbit", "continue_periodic_orbit", "PeriodicOrbit", "PeriodicOrbitProblem",
    "ShootingError", "OrbitBranch", "harmonic_transfer", "HarmonicTransferFunction",
    "HarmonicTruncationWarning", "bode_compare", "lift", "periodic_lqr", "PeriodicLQR", "h2_norm",
    "PiecewisePolynomialMatrix", "periodic_lqe", "PeriodicLQE", "periodic_lqg", "PeriodicLQG",
    "hinf_norm", "step_response", "impulse_response", "LTPSimulationWarning", "UserInputError",
]
