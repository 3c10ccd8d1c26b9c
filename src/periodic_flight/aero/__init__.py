"""Aerodynamic models of flapping wings behind one interface (:class:`AeroModel`).

No module here imports :mod:`periodic_flight.flight` or :mod:`periodic_flight.cfd`: a model
sees only the wing's geometry and prescribed motion (:class:`WingMotion`) and the body motion,
in SI units. :class:`AeroModel` declares what a model can do (``symbolic``, ``memory``,
``loads_many``, ``tabulate``, the coupled-flow hooks), each with a working default.
"""

from ._coefficients import DICKINSON_1999 as DICKINSON_1999
from ._coefficients import WANG_2004 as WANG_2004
from ._coefficients import ForceCoefficients as ForceCoefficients
from ._delta import check_delta as check_delta
from ._delta import delta_vector as delta_vector
from ._interface import AeroModel as AeroModel
from ._interface import CoupledFlow as CoupledFlow
from ._interface import NoAerodynamics as NoAerodynamics
from ._interface import Tabulated as Tabulated
from ._interface import WingMotion as WingMotion
from ._interface import check_loads as check_loads
from ._interface import wing_angular_velocity as wing_angular_velocity
from ._planform import BetaPlanform as BetaPlanform
from ._quasi_steady import QuasiSteady as QuasiSteady
from ._table_files import TabulatedDataError as TabulatedDataError

__all__ = [
    "AeroModel", "CoupledFlow", "NoAerodynamics", "QuasiSteady", "Tabulated", "WingMotion",
    "BetaPlanform", "ForceCoefficients", "DICKINSON_1999", "WANG_2004", "check_delta",
    "check_loads", "wing_angular_velocity", "TabulatedDataError", "delta_vector",
]
