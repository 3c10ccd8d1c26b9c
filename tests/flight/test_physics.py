"""Physics any sound model must show (flight-model §6, §11, §13), asserted loosely.

Not the paper's numbers (they come from a 3D flow solver): the mode structure of §11, φ̄ near
the geometric estimate of §6, a body oscillation on the orbit far larger for the hawkmoth
(26 Hz, heavy wings) than for the dronefly (164 Hz), and wing-inertial loads of the same order
as the aerodynamic ones.
"""

import math

import numpy as np
import pytest

from periodic_flight.aero import QuasiSteady
from periodic_flight.flight import (
    FlightModel,
    linearize,
    load_insect,
    nearest_hover,
    stability_analysis,
)


@pytest.fixture(scope="module")
def hawkmoth():
    model = FlightModel(load_insect("hawkmoth"), QuasiSteady())
    return model, nearest_hover(model)


def test_body_oscillation_far_larger_for_the_hawkmoth(dronefly_hover, hawkmoth):
    _, hm = hawkmoth
    df_ptp = np.ptp(dronefly_hover.state(np.linspace(0, 1, 801)), axis=1)
    hm_ptp = np.ptp(hm.state(np.linspace(0, 1, 801)), axis=1)
    # u/U, q T and θ: several times larger (measured 6x, 12x, 10x)
    assert hm_ptp[0] > 3 * df_ptp[0]
    assert hm_ptp[2] > 5 * df_ptp[2]
    assert hm_ptp[3] > 5 * df_ptp[3]
    assert math.degrees(hm_ptp[3]) > 2.0 > math.degrees(df_ptp[3])


def test_phi_bar_near_the_geometric_estimate(hawkmoth):
    # §6: the centre of mass 5.2 mm behind the hinge, lift near r2: φ̄ ≈ 12° for the hawkmoth
    _, hm = hawkmoth
    assert hm.params_deg["phi_bar"] == pytest.approx(12.0, abs=2.5)


def test_hawkmoth_mode_structure_and_inertial_loads(hawkmoth):
    model, hm = hawkmoth
    result = stability_analysis(model, hm, sys=linearize(model, hm, inputs=()))
    assert result.has_reference_structure("floquet"), result
    assert result.has_reference_structure("averaged"), result
    # wing-inertial loads of the same order as the aerodynamic ones (§13)
    ratio = np.ptp(hm.inertial_loads, axis=1) / np.ptp(hm.aero_loads, axis=1)
    assert np.all((ratio[:2] > 0.1) & (ratio[:2] < 10))
