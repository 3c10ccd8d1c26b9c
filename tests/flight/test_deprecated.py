"""The names of the previous release still work, and warn naming their replacement."""

import dataclasses

import control
import numpy as np
import pytest

import periodic_flight.cfd as cfd
import periodic_flight.flight as flight
import periodic_flight.shooting as shooting
from periodic_flight.flight import NumericOptions, TrimResult, linearize, nearest_hover, trim


@pytest.mark.parametrize("name, replacement", [
    ("analyze_numeric", "analyze"), ("trim_numeric", "trim"),
    ("linearize_numeric", "linearize"), ("averaged_model_numeric", "averaged_model"),
    ("averaged_derivatives_numeric", "averaged_derivatives"),
    ("tabulated_model", "tabulate"), ("NearestHover", "nearest_hover"),
    ("NumericTrimResult", "TrimResult"), ("CorrectedAero", "NumericOptions"),
    ("StabilityPlot", "ControlPlot")])
def test_every_deprecated_name_warns_with_its_replacement(name, replacement):
    with pytest.warns(DeprecationWarning, match=replacement):
        obj = getattr(flight, name)
    assert callable(obj) and name not in flight.__all__


def test_unknown_names_still_fail():
    with pytest.raises(AttributeError, match="no_such_name"):
        flight.no_such_name  # noqa: B018


def test_nearest_hover_class_builds_a_trim_result(dronefly_hover):
    with pytest.warns(DeprecationWarning):
        NearestHover = flight.NearestHover  # noqa: N806
    phi = dronefly_hover.params["stroke_amplitude"]
    r = NearestHover(dronefly_hover, "stroke_amplitude", phi, 1.01 * phi, 0.01, 0.009, 0.98, 1.0)
    assert isinstance(r, TrimResult) and r.nearest.change == 0.01
    assert r.describe().startswith("nearest hover: stroke_amplitude changed by +1.000 %")
    np.testing.assert_array_equal(r.x0, dronefly_hover.x0)
    with pytest.warns(DeprecationWarning):
        assert flight.NumericTrimResult is TrimResult
    with pytest.warns(DeprecationWarning):
        assert flight.StabilityPlot is control.ControlPlot


def test_trim_with_nearest_is_nearest_hover(dronefly_model, dronefly_hover):
    with pytest.warns(DeprecationWarning, match="nearest_hover"):
        r = trim(dronefly_model, nearest=True)
    assert r.nearest is None  # the dronefly trims with its kinematics
    assert r.params == nearest_hover(dronefly_model).params == dronefly_hover.params


def test_linearize_delta_keyword(dronefly_model, dronefly_hover):
    with pytest.warns(DeprecationWarning, match="NumericOptions"):
        old = linearize(dronefly_model, dronefly_hover, method="central", delta=0.005, inputs=())
    new = linearize(dronefly_model, dronefly_hover, method="central", inputs=(),
                    options=NumericOptions(delta=0.005))
    t = np.array([0.1, 0.37, 0.8])
    np.testing.assert_array_equal(old.A(t), new.A(t))


def test_shooting_and_cfd_names():
    with pytest.warns(DeprecationWarning, match="ControlPlot"):
        assert shooting.OrbitPlot is control.ControlPlot
    with pytest.warns(DeprecationWarning, match="averaged_derivatives"):
        md = cfd.MeanDerivatives
    d = md(mean_loads=np.zeros(3), derivatives=np.eye(3), delta=np.ones(3), cycles=[1] * 7)
    assert dataclasses.is_dataclass(d) and d.cycles.dtype.kind == "i"
