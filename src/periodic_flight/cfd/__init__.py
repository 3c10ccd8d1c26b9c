"""Compact flow solvers: the 2D Navier–Stokes wing section and the 3D vortex lattice (``vlm``).

The 2D section solver has two layers (aerodynamics §2):

* the solver (``_solver``): vorticity–stream-function formulation in the wing-fixed frame on
  an elliptic body-fitted grid (Wang, J. Fluid Mech. 2000): FFT in θ and tridiagonal solves in
  μ for the stream function, Thom's no-slip wall vorticity, forces from the wall pressure and
  shear, the validation cases; it imports nothing of :mod:`periodic_flight.aero`;
* the flight adapter (``_adapter``): :class:`SectionCFD`, an
  :class:`periodic_flight.aero.AeroModel` (numeric, with flow memory) — the r₂ section
  kinematics, periodic runs, their cache, strip similarity, the coupled section flow.

The 3D unsteady vortex lattice (aerodynamics §2b) lives in :mod:`periodic_flight.cfd.vlm`, with
the same split: solver modules that import nothing of :mod:`periodic_flight.aero`, and the
adapter :class:`VortexLattice`.

See ``docs/cfd.rst``, ``docs/cfd-flight.rst`` and ``docs/vortex-lattice.rst``.
"""

from ._adapter._cache import SOLVER_VERSION as SOLVER_VERSION
from ._adapter._cache import CacheWarning as CacheWarning
from ._adapter._cache import RunCache as RunCache
from ._adapter._cache import default_cache_dir as default_cache_dir
from ._adapter._coupled import CoupledSection as CoupledSection
from ._adapter._coupled import DrivenSectionMotion as DrivenSectionMotion
from ._adapter._periodic_run import PhaseAverage as PhaseAverage
from ._adapter._periodic_run import SectionRun as SectionRun
from ._adapter._periodic_run import mean_statistics as mean_statistics
from ._adapter._section import SectionCFD as SectionCFD
from ._adapter._section import SectionLoads as SectionLoads
from ._adapter._section_motion import SectionKinematics as SectionKinematics
from ._adapter._section_motion import StripGeometry as StripGeometry
from ._adapter._section_motion import section_kinematics as section_kinematics
from ._adapter._section_motion import strip_geometry as strip_geometry
from ._solver._analysis import recirculation_length as recirculation_length
from ._solver._analysis import shedding_statistics as shedding_statistics
from ._solver._boundary import FarField as FarField
from ._solver._boundary import WallVorticity as WallVorticity
from ._solver._errors import CFDError as CFDError
from ._solver._errors import GridResolutionError as GridResolutionError
from ._solver._forces import SurfaceLoads as SurfaceLoads
from ._solver._forces import surface_loads as surface_loads
from ._solver._forces import wall_pressure as wall_pressure
from ._solver._grid import EllipticGrid as EllipticGrid
from ._solver._grid import circle_grid as circle_grid
from ._solver._grid import ellipse_grid as ellipse_grid
from ._solver._motion import FrameState as FrameState
from ._solver._motion import RigidMotion as RigidMotion
from ._solver._motion import hovering as hovering
from ._solver._motion import translation as translation
from ._solver._poisson import make_poisson as make_poisson
from ._solver._simulate import FlowResult as FlowResult
from ._solver._simulate import SolverOptions as SolverOptions
from ._solver._simulate import check_resolution as check_resolution
from ._solver._simulate import simulate as simulate
from ._solver._simulate import stepper as stepper
from ._solver._stepping import FlowState as FlowState
from ._solver._stepping import initial_state as initial_state
from ._solver._stepping import make_step as make_step
from ._solver._validate import ValidationResult as ValidationResult
from ._validation import CASES as CASES
from ._validation import validate as validate
from .vlm import VLMError as VLMError
from .vlm import VortexLattice as VortexLattice
from .vlm import WingbeatLoads as WingbeatLoads

__all__ = [
    # the solver
    "EllipticGrid", "ellipse_grid", "circle_grid", "FarField", "WallVorticity", "make_poisson",
    "FrameState", "RigidMotion", "hovering", "translation", "FlowState", "initial_state",
    "make_step", "SolverOptions", "FlowResult", "simulate", "stepper", "check_resolution",
    "SurfaceLoads", "surface_loads", "wall_pressure", "recirculation_length",
    "shedding_statistics", "CASES", "ValidationResult", "validate", "CFDError",
    "GridResolutionError",
    # the flight adapter
    "SectionCFD", "SectionLoads", "SectionKinematics", "StripGeometry", "section_kinematics",
    "strip_geometry", "SectionRun", "PhaseAverage", "mean_statistics", "RunCache",
    "CacheWarning", "SOLVER_VERSION", "default_cache_dir", "CoupledSection",
    "DrivenSectionMotion",
]


def __getattr__(name):
    """``MeanDerivatives``, kept for one release with a DeprecationWarning."""
    if name == "MeanDerivatives":
        import warnings

        from ._adapter._section import MeanDerivatives

        warnings.warn("periodic_flight.cfd.MeanDerivatives is deprecated and will be removed "
                      "in the next release; use periodic_flight.flight.averaged_derivatives "
                      "(an AveragedDerivatives)", DeprecationWarning, stacklevel=2)
        return MeanDerivatives
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
