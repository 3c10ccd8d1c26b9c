"""Longitudinal flight dynamics of hovering insects: one pipeline for every aerodynamic model.

Insects as data (:func:`load_insect`), the units of flight-model §5 (:func:`reference_scales`),
the prescribed wing kinematics of §4, the multibody equations of motion (:class:`FlightModel`),
the hover problem (:func:`hover_problem`) and its solution (:func:`trim`, :func:`nearest_hover`),
the LTP model (:func:`linearize`), the nonlinear flight as a python-control system
(:func:`nonlinear_system`), the averaged model of §11 (:func:`averaged_model`), the
disturbance cases of §12 and the whole analysis (:func:`analyze`). Each works for every
:class:`periodic_flight.aero.AeroModel`, symbolic or numeric; the numeric knobs are one
:class:`NumericOptions`.
"""

from ._analyze import FlightAnalysis as FlightAnalysis
from ._analyze import analyze as analyze
from ._averaged import AveragedDerivatives as AveragedDerivatives
from ._averaged import averaged_derivatives as averaged_derivatives
from ._averaged import averaged_model as averaged_model
from ._capacity import max_weight_fraction as max_weight_fraction
from ._coupled import CoupledResult as CoupledResult
from ._coupled import coupled_simulation as coupled_simulation
from ._coupled import make_simulator as make_simulator
from ._deprecated import trim as trim
from ._disturbance import DisturbanceResponse as DisturbanceResponse
from ._disturbance import disturbance_response as disturbance_response
from ._disturbance import disturbance_responses as disturbance_responses
from ._eom import KINEMATIC_PARAMETERS as KINEMATIC_PARAMETERS
from ._eom import STATES as STATES
from ._eom import FlightModel as FlightModel
from ._hover import HoverProblem as HoverProblem
from ._hover import hover_problem as hover_problem
from ._insect import Air as Air
from ._insect import Body as Body
from ._insect import Insect as Insect
from ._insect import InsectDataError as InsectDataError
from ._insect import Kinematics as Kinematics
from ._insect import Wing as Wing
from ._insect import builtin_insects as builtin_insects
from ._insect import load_insect as load_insect
from ._kinematics import flip_angle as flip_angle
from ._kinematics import stroke_angle as stroke_angle
from ._kinematics import wing_rotation as wing_rotation
from ._linearize import INPUT_NAMES as INPUT_NAMES
from ._linearize import linearize as linearize
from ._nearest import nearest_hover as nearest_hover
from ._nonlinear import FlightSystem as FlightSystem
from ._nonlinear import nonlinear_system as nonlinear_system
from ._options import NumericOptions as NumericOptions
from ._registry import AERO_MODELS as AERO_MODELS
from ._registry import aero_model as aero_model
from ._report import paper_results as paper_results
from ._stability import Mode as Mode
from ._stability import StabilityAnalysis as StabilityAnalysis
from ._stability import stability_analysis as stability_analysis
from ._sweep import SweepResult as SweepResult
from ._sweep import sweep as sweep
from ._trim_result import DefectCorrection as DefectCorrection
from ._trim_result import NearestChange as NearestChange
from ._trim_result import TrimError as TrimError
from ._trim_result import TrimResult as TrimResult
from ._units import ReferenceScales as ReferenceScales
from ._units import reference_scales as reference_scales

__all__ = [
    "Air", "Body", "Insect", "InsectDataError", "Kinematics", "Wing", "builtin_insects",
    "load_insect", "ReferenceScales", "reference_scales", "flip_angle", "stroke_angle",
    "wing_rotation", "KINEMATIC_PARAMETERS", "STATES", "FlightModel", "HoverProblem",
    "hover_problem", "trim", "TrimResult", "TrimError", "NearestChange", "DefectCorrection",
    "nearest_hover", "max_weight_fraction", "NumericOptions", "INPUT_NAMES", "linearize",
    "FlightSystem", "nonlinear_system",
    "AveragedDerivatives", "averaged_derivatives", "averaged_model", "Mode",
    "StabilityAnalysis", "stability_analysis", "DisturbanceResponse", "disturbance_response",
    "disturbance_responses", "CoupledResult", "coupled_simulation", "make_simulator",
    "AERO_MODELS", "aero_model", "FlightAnalysis", "analyze", "paper_results", "sweep",
    "SweepResult",
]


def __getattr__(name):
    """The names of the previous release, with a DeprecationWarning naming the replacement."""
    from . import _deprecated

    if name in _deprecated.REPLACEMENTS:
        obj, replacement = _deprecated.REPLACEMENTS[name]
        _deprecated.warn(name, replacement)
        return obj
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
