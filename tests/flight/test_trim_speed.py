"""The cheap parts of the trim: the held-body first guess and the cache of built problems."""

import math

import numpy as np
import pytest

from periodic_flight._quadrature import wingbeat_rule
from periodic_flight.flight import _hover as hover_module
from periodic_flight.flight import trim
from periodic_flight.flight._shooting_trim import held_body_guess


def test_wingbeat_quadrature_exact_on_pieces():
    # Composite Gauss-Legendre: weights sum to the period; a function with kinks at the
    # breakpoints (|t - 1/2| and a ramp starting at the flip) is integrated to rounding.
    nodes, weights = wingbeat_rule(0.3)
    assert weights.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.all((nodes > 0) & (nodes < 1))
    f = np.abs(nodes - 0.5) ** 3 + np.maximum(nodes - 0.35, 0.0) ** 2
    exact = 2 * 0.5 ** 4 / 4 + 0.65 ** 3 / 3
    assert weights @ f == pytest.approx(exact, rel=1e-13)


def test_held_body_guess_close_to_trim(dronefly_model, dronefly_hover):
    """The held-body balance is within a degree of the trim, x(0) within 15 % of the orbit's."""
    x0, params = held_body_guess(dronefly_model)
    r = dronefly_hover
    for name in ("alpha_d", "alpha_u"):
        assert math.degrees(params[name]) == pytest.approx(r.params_deg[name], abs=1.0)
    assert math.degrees(params["phi_bar"]) == pytest.approx(r.params_deg["phi_bar"], abs=0.2)
    # measured: 19.35/20.58/3.03 deg against 19.70/20.89/2.99
    assert np.abs(x0 - r.x0).max() < 0.15 * np.abs(r.x0).max()
    # A better start than the old default (alpha = 35 deg, x0 = 0): fewer Newton iterations.
    assert r.iterations <= 5


def test_second_trim_builds_nothing(dronefly_model, dronefly_hover, monkeypatch):
    built = []

    class Counting(hover_module.PeriodicOrbitProblem):
        def __init__(self, *args, **kwargs):
            built.append("orbit")
            super().__init__(*args, **kwargs)

    def counting_hover_problem(*args, **kwargs):
        built.append("hover")
        return hover_problem(*args, **kwargs)

    hover_problem = hover_module.hover_problem
    monkeypatch.setattr(hover_module, "PeriodicOrbitProblem", Counting)
    monkeypatch.setattr(hover_module, "hover_problem", counting_hover_problem)
    monkeypatch.setattr(hover_module, "held_body_problem", None)  # would fail if called
    again = trim(dronefly_model)
    assert built == []
    # the same root: it starts from the last answer and stops at once
    assert again.iterations == 0
    for name in again.free:
        assert again.params[name] == pytest.approx(dronefly_hover.params[name], abs=1e-10)
    # other fixed values go to the built problem: a larger stroke needs smaller angles
    amp = 1.02 * dronefly_hover.params["stroke_amplitude"]
    bigger = trim(dronefly_model, fixed={"stroke_amplitude": amp})
    assert built == []
    assert bigger.params["stroke_amplitude"] == amp
    assert bigger.problem.fixed["stroke_amplitude"] == amp
    assert bigger.params_deg["alpha_d"] < dronefly_hover.params_deg["alpha_d"] - 0.2
    assert -bigger.mean_aero[1] == pytest.approx(bigger.weight_nd, rel=0.01)
