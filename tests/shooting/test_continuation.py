"""continue_periodic_orbit: closed-form branch, and the Duffing folds (hysteresis)."""

import casadi as ca
import numpy as np
import pytest

from periodic_flight.shooting import (
    OrbitBranch,
    PeriodicOrbitProblem,
    ShootingError,
    continue_periodic_orbit,
)

from .systems import DUFFING_T, reference_flow

ZETA, WN, OM = 0.1, 1.5, 1.0


def test_linear_branch_matches_closed_form():
    def f(t, x, p):
        return [x[1], -2 * ZETA * WN * x[1] - WN ** 2 * x[0] + p["F"] * ca.cos(OM * t)]

    problem = PeriodicOrbitProblem(f, [0.0, 0.0], 2 * np.pi / OM, fixed={"F": 0.0})
    values = np.linspace(0.0, 2.0, 6)
    branch = continue_periodic_orbit(problem, "F", values)
    assert isinstance(branch, OrbitBranch) and branch.complete and len(branch) == 6
    H = 1 / (WN ** 2 - OM ** 2 + 2j * ZETA * WN * OM)
    for F, orbit in zip(branch.reached, branch.orbits):
        np.testing.assert_allclose(orbit.x0, [(F * H).real, (1j * OM * F * H).real],
                                   atol=1e-10)
        assert orbit.fixed == {"F": F}
    assert "complete" in repr(branch)
    assert branch.plot().lines[0, 0][0].get_label() == "amplitude"


def duffing(t, x, p):
    return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["F"] * ca.cos(1.2 * t)]


@pytest.fixture(scope="module")
def problem():
    return PeriodicOrbitProblem(duffing, [0.05, 0.0], DUFFING_T, fixed={"F": 0.05},
                                integrator="rk")


def test_duffing_continuation_stops_at_the_folds_of_the_resonance(problem):
    # x'' + 0.2x' + x + x³ = F cos 1.2t: the response curve in F is S-shaped near F ≈ 0.175;
    # going up, the lower branch ends at a fold; going down, the upper branch ends at another
    up = continue_periodic_orbit(problem, "F", np.linspace(0.05, 0.3, 26), throw=False)
    down = continue_periodic_orbit(problem, "F", np.linspace(0.3, 0.05, 26), throw=False)
    for branch in (up, down):
        assert not branch.complete and "fold" in branch.message
        last = branch.orbits[-1]
        # the last orbit before the fold is a genuine orbit (scipy check)
        F = last.fixed["F"]
        end = reference_flow(lambda t, x: np.array(
            [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + F * np.cos(1.2 * t)]), last.x0, 0,
            DUFFING_T)
        np.testing.assert_allclose(end, last.x0, atol=1e-9)
    lower_fold, upper_fold = up.reached[-1], down.reached[-1]
    assert 0.16 <= lower_fold < 0.18 and 0.17 < upper_fold <= 0.19
    amp_up = np.ptp(up.orbits[-1].states[0])
    amp_down = np.ptp(down.orbits[-1].states[0])
    assert amp_down > 1.5 * amp_up  # two branches: the hysteresis of the hardening spring
    # the branch grows monotonically in amplitude on each side
    amps = [np.ptp(o.states[0]) for o in up.orbits]
    assert np.all(np.diff(amps) > 0)


def test_fold_raises_with_the_partial_branch(problem):
    with pytest.raises(ShootingError, match="fold") as info:
        continue_periodic_orbit(problem, "F", np.linspace(0.15, 0.25, 6))
    err = info.value
    assert isinstance(err.branch, OrbitBranch) and len(err.branch) >= 2
    assert err.hint


def test_continuation_argument_errors(problem):
    with pytest.raises(ValueError, match="param: 'G' is not a parameter"):
        continue_periodic_orbit(problem, "G", [0.1, 0.2])
    with pytest.raises(ValueError, match="strictly monotone"):
        continue_periodic_orbit(problem, "F", [0.1, 0.3, 0.2])
    with pytest.raises(ValueError, match="values: expected finite"):
        continue_periodic_orbit(problem, "F", [])
    free = PeriodicOrbitProblem(
        lambda t, x, p: [-x[0] + p["b"] + ca.cos(t)], [0.0], 2 * np.pi, params={"b": 0.0},
        mean_conditions=[lambda t, x, p: x[0] - 1])
    with pytest.raises(ValueError, match="free parameter"):
        continue_periodic_orbit(free, "b", [0.1, 0.2])
