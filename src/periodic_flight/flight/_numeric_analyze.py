r"""The hover analysis of :func:`analyze` for a numeric (non-differentiable) aerodynamic model.

Same pipeline and the same :class:`FlightAnalysis` (hence the same ``summary.json`` schema,
report and figures) as :func:`analyze`, with each symbolic step replaced by its numeric
counterpart:

1. trim by defect correction on a symbolic base model (:func:`trim_numeric`);
2. the LTP model from the orbit run and the ±Δ runs (§9, :func:`tabulated_model`,
   :func:`linearize_numeric`: A(t) and B(t) with the inertial and gravity terms exact);
3. the averaged model of §11 from held-body ±Δ runs (:func:`averaged_model_numeric`) and the
   cycle mean of A(t);
4. the disturbance cases of §12, when the model can be simulated together with the body
   (it has ``periodic_flow``, as :class:`periodic_flight.cfd.SectionCFD`): the equations of
   motion coupled with the flow (:func:`make_simulator`), started on the converged flow of the
   orbit run, against the three linear models (:func:`disturbance_responses`);
5. the Bode comparison, as for a symbolic model.
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["analyze_numeric"]


def analyze_numeric(insect, aero=None, *, base=None, hover=None, delta=0.01,
                    parameter_step: float = 0.01, samples: int | None = None,
                    tol: float = 1e-4, executor=None, bode: bool = True,
                    disturbances=(), progress=None, trim_options=None):
    r"""Trim, linearise and analyse the hover with a numeric aerodynamic model.

    Parameters
    ----------
    insect : str, path, Insect or FlightModel
        As :func:`analyze` (a FlightModel brings its own ``aero``).
    aero : AeroModel
        The numeric model (``loads_numeric``); ignored when ``insect`` is a FlightModel.
    base : AeroModel, optional
        Symbolic base model of the defect correction (default QuasiSteady()).
    hover : TrimResult, optional
        A hover of this model already found (skips the trim).
    delta : float or (3,) array_like
        Δu, Δw, Δq of the runs (units of §5).
    parameter_step : float
        δ (rad) of the kinematic-parameter runs (control derivatives).
    samples : int, optional
        Samples per wingbeat of the orbit runs (default :data:`._numeric_aero.SAMPLES`).
    tol : float
        Numeric trim residual tolerance (:func:`trim_numeric`).
    executor : optional
        ``submit``-able executor for the independent runs.
    bode : bool
        Run the Bode comparison.
    disturbances : sequence of str
        Cases of §12 (letters or names) to simulate coupled with the flow; needs
        ``aero.periodic_flow`` (else a note says they were not run).
    progress : callable, optional
        Called with a short message before each stage.
    trim_options : mapping, optional
        Keywords of :func:`trim_numeric`.

    Returns
    -------
    FlightAnalysis
        ``model`` is ``FlightModel(insect, tabulated)`` (the first-order model the linear
        analysis used), ``aero`` the numeric model's class name, ``trim`` the
        :class:`NumericTrimResult`, ``notes`` what was not run and why.

    Notes
    -----
    Numeric evaluations: the defect-correction iterations, then 7 orbit runs, 2 per input
    (4 inputs), and 7 + 8 held-body runs.
    """
    from ..aero import AeroModel
    from ..ltp import average
    from ._analyze import FlightAnalysis, Stopwatch, bode_stage
    from ._defect_trim import trim_numeric
    from ._eom import FlightModel
    from ._insect import Insect, load_insect
    from ._numeric_aero import SAMPLES, linearize_numeric, tabulated_model
    from ._numeric_averaged import averaged_model_numeric
    from ._stability import stability_analysis

    say = progress or (lambda msg: None)
    watch = Stopwatch()

    if isinstance(insect, FlightModel):
        model = insect
    else:
        if not isinstance(aero, AeroModel):
            raise ValueError(f"aero={aero!r}: pass the numeric AeroModel instance (e.g. "
                             "periodic_flight.cfd.SectionCFD(...))")
        data = insect if isinstance(insect, Insect) else load_insect(insect)
        model = FlightModel(data, aero)
    data = model.insect
    name = type(model.aero).__name__
    n = SAMPLES if samples is None else int(samples)
    if hover is None:
        say(f"{data.name}: trim by defect correction ({name})")
        options = dict(trim_options or {})
        options.setdefault("samples", n)
        hover = trim_numeric(model, base=base, tol=tol, progress=progress, **options)
    watch.lap("trim")
    say(f"{data.name}: ±Δ runs, LTP model and Floquet analysis")
    tab = tabulated_model(model, hover, delta=delta, samples=n, executor=executor)
    tab_model = FlightModel(data, tab, gravity=model.gravity)
    sys = linearize_numeric(model, hover, delta=delta, parameter_step=parameter_step,
                            tabulated=tab, executor=executor)
    avg = averaged_model_numeric(model, hover, delta=delta, parameter_step=parameter_step,
                                 executor=executor)
    stab = stability_analysis(tab_model, hover, sys=sys, averaged=avg)
    cmean = average(sys)
    watch.lap("linear_models")
    responses, notes = {}, []
    if disturbances and not callable(getattr(model.aero, "periodic_flow", None)):
        notes.append(f"disturbance cases of §12 not run: {name} cannot be simulated coupled "
                     "with the body (it has no periodic_flow to start from)")
    elif disturbances:
        from ._coupled import make_simulator
        from ._disturbance import disturbance_responses
        from ._numeric_aero import orbit_samples, uniform_phase

        say(f"{data.name}: disturbance simulations {tuple(disturbances)} coupled with {name}")
        t, x, _ = orbit_samples(model, hover, uniform_phase(n))  # the orbit run of ``tab``
        flow = model.aero.periodic_flow(model.wing_motion(hover.params), t, x)
        simulate = make_simulator(model, params=hover.params, initial_flow=flow)
        responses = disturbance_responses(tab_model, hover, cases=tuple(disturbances),
                                          sys=sys, averaged=avg, cycle_mean=cmean,
                                          simulate=simulate)
        watch.lap("disturbances")
    bode_info, bode_data = bode_stage(sys, avg, bode, say, watch, data.name)
    return FlightAnalysis(insect=data, aero=name, model=tab_model, trim=hover, sys=sys,
                          averaged=avg, cycle_mean=cmean, stability=stab,
                          disturbances=MappingProxyType(responses),
                          bode=MappingProxyType(bode_info), timing_s=watch.timing(),
                          notes=tuple(notes), _bode=bode_data)
