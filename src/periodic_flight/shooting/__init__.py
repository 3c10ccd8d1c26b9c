"""Periodic orbits of periodically forced systems by shooting on CasADi.

:func:`find_periodic_orbit` solves for the orbit (and free parameters fixed by cycle-mean or
point conditions), :class:`PeriodicOrbitProblem` keeps the CasADi functions for re-solves,
:func:`continue_periodic_orbit` traces a branch in a parameter, :func:`max_load_fraction`
and :func:`min_relative_change` find the fold of a one-parameter family. A :class:`PeriodicOrbit`
carries the orbit, its stiff-safe Floquet multipliers and its linearisation as an
:class:`~periodic_flight.LTPSystem`.
"""

from ._continuation import OrbitBranch as OrbitBranch
from ._continuation import continue_periodic_orbit as continue_periodic_orbit
from ._errors import ShootingError as ShootingError
from ._find import find_periodic_orbit as find_periodic_orbit
from ._fold import max_load_fraction as max_load_fraction
from ._fold import min_relative_change as min_relative_change
from ._orbit import PeriodicOrbit as PeriodicOrbit
from ._problem import PeriodicOrbitProblem as PeriodicOrbitProblem

__all__ = [
    "find_periodic_orbit", "PeriodicOrbitProblem", "PeriodicOrbit", "continue_periodic_orbit",
    "OrbitBranch", "ShootingError", "max_load_fraction", "min_relative_change",
]


def __getattr__(name):
    """``OrbitPlot``, kept for one release with a DeprecationWarning."""
    if name == "OrbitPlot":
        import warnings

        import control

        warnings.warn("periodic_flight.shooting.OrbitPlot is deprecated and will be removed in "
                      "the next release; plots return control.ControlPlot", DeprecationWarning,
                      stacklevel=2)
        return control.ControlPlot
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
