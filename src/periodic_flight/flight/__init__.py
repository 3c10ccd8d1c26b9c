"""Longitudinal flight dynamics of hovering insects (model reference: hovering-insect-model.md).

Insects as data (:func:`load_insect`), the units of §5 (:func:`reference_scales`), the prescribed
wing kinematics of §4, the multibody equations of motion (:class:`FlightModel`), the hover
(periodic-orbit) problem (:func:`hover_problem`) and its solution (:func:`trim`).
"""

from ._analyze import FlightAnalysis as FlightAnalysis
from ._analyze import analyze as analyze
from ._analyze import paper_results as paper_results
from ._averaged import AveragedDerivatives as AveragedDerivatives
from ._averaged import averaged_derivatives as averaged_derivatives
from ._averaged import averaged_model as averaged_model
from ._coupled import CoupledResult as CoupledResult
from ._coupled import coupled_simulation as coupled_simulation
from ._coupled import make_simulator as make_simulator
from ._defect_trim import NumericTrimResult as NumericTrimResult
from ._defect_trim import trim_numeric as trim_numeric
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
from ._nearest import NearestHover as NearestHover
from ._nearest import max_weight_fraction as max_weight_fraction
from ._nearest import nearest_hover as nearest_hover
from ._numeric_aero import CorrectedAero as CorrectedAero
from ._numeric_aero import linearize_numeric as linearize_numeric
from ._numeric_aero import tabulated_model as tabulated_model
from ._numeric_analyze import analyze_numeric as analyze_numeric
from ._numeric_averaged import averaged_derivatives_numeric as averaged_derivatives_numeric
from ._numeric_averaged import averaged_model_numeric as averaged_model_numeric
from ._stability import Mode as Mode
from ._stability import StabilityAnalysis as StabilityAnalysis
from ._stability import StabilityPlot as StabilityPlot
from ._stability import stability_analysis as stability_analysis
from ._trim import TrimError as TrimError
from ._trim import TrimResult as TrimResult
from ._trim import trim as trim
from ._units import ReferenceScales as ReferenceScales
from ._units import reference_scales as reference_scales
