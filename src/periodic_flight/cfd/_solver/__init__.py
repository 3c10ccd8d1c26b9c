"""The 2D section flow solver: grid, operators, boundary conditions, stepping, forces, validation.

Vorticity–stream-function formulation in the wing-fixed frame on an elliptic body-fitted grid
(Wang, J. Fluid Mech. 2000; aerodynamics §2): pure functions on arrays and a frozen grid
(``make_step(grid, ...)`` returns ``step(state) -> state``). Nothing here imports
:mod:`periodic_flight.aero` or knows about wings: a rigid 2D motion in, flow and loads out. The
public names are those of :mod:`periodic_flight.cfd`.
"""

__all__: list[str] = []
