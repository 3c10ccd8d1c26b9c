"""The section solver as an aerodynamic model of flapping wings (:class:`SectionCFD`).

The flight adapter of the 2D solver (:mod:`.._solver`): the section kinematics of a 3D wing
and body motion (``_section_motion``), periodic and phase-averaged runs (``_periodic_run``),
their on-disk cache (``_cache``), strip similarity to the wings' loads and the
:class:`~periodic_flight.aero.AeroModel` abilities (``_section``), and the flow stepped with
the body (``_coupled``). The public names are those of :mod:`periodic_flight.cfd`.
"""

__all__: list[str] = []
