"""VortexLattice adapter end to end on the dronefly at a tiny resolution."""

import math

import numpy as np
import pytest

import periodic_flight.flight as fl
from periodic_flight.aero import QuasiSteady
from periodic_flight.cfd import VLMError, VortexLattice
from periodic_flight.cfd._adapter._section_motion import wing_frames
from periodic_flight.cfd.vlm._hover_case import hover_wing
from periodic_flight.cfd.vlm._periodic import run_wingbeats


@pytest.fixture(scope="module")
def wing():
    return fl.FlightModel(fl.load_insect("dronefly"), QuasiSteady()).wing_motion(
        {"alpha_d": math.radians(20.0), "alpha_u": math.radians(21.0),
         "phi_bar": math.radians(3.0)})


def test_hover_case_is_the_dronefly(wing):
    # the validation case's plain numbers give flight's wing motion of the dronefly
    case = hover_wing()
    assert case.planform == wing.planform and case.hinge == wing.hinge
    assert (case.period, case.pitch_axis, case.density, case.kinematic_viscosity) == (
        wing.period, wing.pitch_axis, wing.density, wing.kinematic_viscosity)
    t = np.linspace(0.0, wing.period, 29)
    for a, b in zip(wing_frames(case, t), wing_frames(wing, t)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())


def test_disk_area_is_the_swept_area(wing):
    np.testing.assert_allclose(VortexLattice(steps_per_cycle=40).disk_area(wing),
                               math.radians(107.1) * 0.0112**2, rtol=1e-9)


def test_loads_end_to_end_and_cache(wing, tmp_path, monkeypatch):
    model = VortexLattice(n_chord=2, n_span=3, steps_per_cycle=12, cycle_tol=10.0,
                          max_cycles=2, cache=tmp_path)
    t = np.linspace(0.0, wing.period, 7, endpoint=False)
    loads = model.loads_numeric(wing, t, np.zeros((t.size, 4)))
    assert loads.shape == (7, 3) and np.isfinite(loads).all()
    import periodic_flight.cfd.vlm._periodic as periodic

    def _no_run(*args, **kwargs):
        raise AssertionError("the second call must come from the cache")

    monkeypatch.setattr(periodic, "simulate", _no_run)
    res = model.wingbeat_loads(wing, t, np.zeros((t.size, 4)))  # from the cache
    np.testing.assert_allclose(res.at(t / wing.period), loads)
    # the wings must carry an upward force (Z_A < 0) in the mean
    assert res.mean[1] < 0


def test_mirror_symmetry_of_the_two_wings(wing):
    # the insect's pair, the left wing explicit, against the mirrored right wing
    from periodic_flight.cfd.vlm import mirror_frames, simulate
    from periodic_flight.cfd.vlm._frames import body_wing_frames

    model = VortexLattice(n_chord=2, n_span=3, steps_per_cycle=12, cache=None)
    rot, om = model.wing_samples(wing)
    t = np.arange(13) * wing.period / 12
    hist = body_wing_frames(t, np.zeros((13, 3)), rot[np.arange(13) % 12],
                            om[np.arange(13) % 12], wing.hinge)
    base = model.problem(wing)
    from dataclasses import replace

    sym = simulate(base, hist)
    two = simulate(replace(base, symmetric=False), mirror_frames(hist))
    m = np.diag([1.0, -1.0, 1.0])
    np.testing.assert_allclose(two.force[:, 0], sym.force[:, 0], rtol=1e-8,
                               atol=1e-10 * np.abs(sym.force).max())
    np.testing.assert_allclose(two.force[:, 1], sym.force[:, 0] @ m, rtol=1e-8,
                               atol=1e-10 * np.abs(sym.force).max())


def test_not_periodic_raises(wing):
    model = VortexLattice(n_chord=2, n_span=3, steps_per_cycle=12, cycle_tol=1e-9,
                          max_cycles=2, cache=None)
    with pytest.raises(VLMError, match="not periodic"):
        model.loads_numeric(wing, [0.0], [[0.0, 0.0, 0.0, 0.0]])


def test_bad_input(wing):
    with pytest.raises(ValueError, match="at least 2 panels"):
        VortexLattice(n_chord=1)
    with pytest.raises(ValueError, match="near_wake_cycles"):
        VortexLattice(near_wake_cycles=3.0, wake_cycles=2.0)
    with pytest.raises(TypeError, match="numeric"):
        VortexLattice().loads(None, 0.0, None)
    model = VortexLattice(n_chord=2, n_span=3, steps_per_cycle=12, cache=None)
    with pytest.raises(ValueError, match="NaN"):
        model.loads_numeric(wing, [0.0, 0.001], [[0.0, np.nan, 0.0, 0.0]] * 2)
    rot, om = model.wing_samples(wing)
    with pytest.raises(ValueError, match="NaN or inf"):
        run_wingbeats(model.problem(wing), rot * np.nan, om, wing.hinge, wing.period,
                      np.zeros((12, 3)), cycles=1)
