"""Non-dimensionalisation: the derived-values table of flight-model §5."""

import pytest

from periodic_flight.flight import load_insect, reference_scales

# U (m/s), T (ms), m*, g*, weight*, nu from Re (m^2/s), as printed (4 significant digits).
TABLE = {
    "dronefly": (3.777, 6.098, 92.61, 0.01584, 1.467, 1.439e-5),
    "hawkmoth": (2.578, 38.31, 14.35, 0.1458, 2.092, 1.429e-5),
}


@pytest.mark.parametrize("name", sorted(TABLE))
def test_derived_table(name):
    s = reference_scales(load_insect(name))
    got = (s.velocity, 1e3 * s.time, s.mass_nd, s.gravity_nd, s.weight_nd, s.nu_from_re)
    # Rounding of the printed table: half a unit in the 4th significant digit.
    assert got == pytest.approx(TABLE[name], rel=6e-4)


def test_scales_consistent():
    ins = load_insect("hawkmoth")
    s = reference_scales(ins)
    rho, S, U, T, c = ins.air.density, ins.wing.area, s.velocity, s.time, ins.wing.mean_chord
    assert s.force == pytest.approx(0.5 * rho * U ** 2 * 2 * S)
    assert s.moment == pytest.approx(s.force * c)
    assert s.mass == pytest.approx(0.5 * rho * U * 2 * S * T)
    assert s.inertia == pytest.approx(0.5 * rho * U ** 2 * 2 * S * c * T ** 2)
    assert s.reynolds == pytest.approx(ins.kinematics.reynolds_number, rel=0.02)
    x = s.state_from_si(s.state_to_si(s.state * 0 + [0.1, -0.2, 3.0, 0.4]))
    assert x == pytest.approx([0.1, -0.2, 3.0, 0.4])
