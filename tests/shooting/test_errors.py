"""Every error path: ill-posed input names its argument, failures raise ShootingError."""

import math
import signal

import casadi as ca
import numpy as np
import pytest

from periodic_flight.shooting import (
    PeriodicOrbitProblem,
    ShootingError,
    continue_periodic_orbit,
    find_periodic_orbit,
)


def decay(t, x, p):
    return [-x[0] + ca.cos(t)]


@pytest.mark.parametrize("kwargs,match", [
    (dict(method="collocation"), "method: expected 'single' or 'multiple'"),
    (dict(integrator="dopri"), "integrator: expected 'cvodes' or 'rk'"),
    (dict(segments=0), "segments: expected a positive integer"),
    (dict(segments=1, method="multiple"), "segments: multiple shooting needs at least 2"),
    (dict(tol=-1.0), "tol: expected a positive tolerance"),
    (dict(names=["a", "b"]), "names: expected 1 state names"),
    (dict(params={"b": 0.0}), "params: 1 free parameter"),
    (dict(mean_conditions=[lambda t, x, p: x[0]]), "params: 0 free parameter"),
    (dict(params={"b": 0.0}, mean_conditions=[lambda t, x, p: x[0]], bounds={"c": (0, 1)}),
     "bounds: 'c' is not a free parameter"),
    (dict(params={"b": 0.0}, mean_conditions=[lambda t, x, p: x[0]], bounds={"b": (1, 0)}),
     "bounds\\['b'\\]: lower 1.0 must be below upper 0.0"),
    (dict(params={"b": 0.0}, mean_conditions=[lambda t, x, p: x[0]], bounds={"b": 3}),
     "bounds\\['b'\\]: expected \\(lower, upper\\)"),
    (dict(fixed=[1.0]), "fixed: expected a dict"),
    (dict(params=[0.0], fixed={"F": 1.0}, mean_conditions=[lambda t, x, p: x[0]]),
     "params: give the free parameters as a dict"),
    (dict(params={"F": 0.0}, fixed={"F": 1.0}, mean_conditions=[lambda t, x, p: x[0]]),
     "fixed: \\['F'\\] also appear in params"),
    (dict(integrator="rk", integrator_options={"abstol": 1e-9}),
     "integrator_options: unknown option"),
    (dict(integrator="rk", integrator_options={"steps": 0}),
     "integrator_options\\['steps'\\]: expected a positive integer"),
    (dict(samples=3), "samples: expected an integer >= 8"),
])
def test_ill_posed_problems_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        find_periodic_orbit(decay, [0.0], 2 * np.pi, **kwargs)


def test_bad_guess_period_and_rhs():
    with pytest.raises(ValueError, match="period: expected a positive"):
        find_periodic_orbit(decay, [0.0], -1.0)
    with pytest.raises(ValueError, match="x0: non-finite"):
        find_periodic_orbit(decay, [np.nan], 1.0)
    with pytest.raises(ValueError, match="x0: has 1 entry but f returns 2 values"):
        find_periodic_orbit(lambda t, x, p: [x[0], x[0]], [0.0], 1.0)
    with pytest.raises(TypeError, match="f: returned NaN on CasADi symbols"):
        find_periodic_orbit(lambda t, x, p: [math.sin(x[0])], [0.0], 1.0)
    with pytest.raises(TypeError, match="f: calling it on CasADi symbols failed"):
        find_periodic_orbit(lambda t, x, p: [x[0] if x[0] > 0 else -x[0]], [0.0], 1.0)
    with pytest.raises(TypeError, match="f: expected a callable"):
        find_periodic_orbit(3.0, [0.0], 1.0)
    with pytest.raises(ValueError, match="f: non-finite value"):
        find_periodic_orbit(lambda t, x, p: [1 / x[0]], [0.0], 1.0)


def test_solve_arguments_are_checked():
    problem = PeriodicOrbitProblem(
        lambda t, x, p: [-x[0] + p["F"] * ca.cos(t)], [0.0], 2 * np.pi, fixed={"F": 1.0})
    with pytest.raises(ValueError, match="x0: expected 1 values"):
        problem.solve([0.0, 1.0])
    with pytest.raises(ValueError, match="fixed: unknown parameter\\(s\\) \\['G'\\]"):
        problem.solve(fixed={"G": 1.0})
    with pytest.raises(ValueError, match="params: unknown free parameter"):
        problem.solve(params={"G": 1.0})


def test_no_convergence_raises_with_history_and_hint():
    # the mean of x² + 1 can never vanish
    with pytest.raises(ShootingError, match="periodic orbit not found") as info:
        find_periodic_orbit(lambda t, x, p: [-x[0] + p[0] + ca.cos(t)], [0.0], 2 * np.pi,
                            params=[0.0], mean_conditions=[lambda t, x, p: x[0] ** 2 + 1])
    err = info.value
    assert err.residuals.size >= 2 and err.residual > 0.1
    assert "residual history" in str(err) and "hint:" in str(err) and err.hint


def test_non_isolated_orbit_raises_singular():
    # undamped x'' + x = cos 2t: every solution is 2π-periodic, the Jacobian Ψ - I vanishes
    with pytest.raises(ShootingError, match="singular") as info:
        find_periodic_orbit(lambda t, x, p: [x[1], -x[0] + ca.cos(2 * t)], [0.3, 0.0],
                            2 * np.pi)
    assert "autonomous" in info.value.hint


@pytest.mark.parametrize("integrator", ["cvodes", "rk"])
def test_integrator_failure_raises(integrator):
    # x' = x² blows up at t = 1/2 from x = 2
    with pytest.raises(ShootingError, match="integrator failed") as info:
        find_periodic_orbit(lambda t, x, p: [x[0] ** 2], [2.0], 1.0, integrator=integrator)
    assert "blow up" in info.value.hint


def test_error_without_history_formats():
    err = ShootingError("plain")
    assert str(err) == "plain" and np.isnan(err.residual) and err.branch is None


def test_rk_error_estimate_too_large_raises():
    # a kink of |sin 3t| inside the fixed steps: the order collapses and the estimate says so
    with pytest.raises(ShootingError, match="step error estimate") as info:
        find_periodic_orbit(lambda t, x, p: [-x[0] + ca.fabs(ca.sin(3 * t))], [0.0],
                            2 * np.pi, integrator="rk", integrator_options={"steps": 2})
    assert "cvodes" in info.value.hint


def test_bad_integrator_options_and_foreign_guess():
    with pytest.raises(ValueError, match="integrator_options: CVODES rejected"):
        find_periodic_orbit(decay, [0.0], 2 * np.pi, integrator_options={"no_such": 1})
    other = find_periodic_orbit(lambda t, x, p: [x[1], -x[0] - x[1] + ca.cos(t)], [0.0, 0.0],
                                2 * np.pi)
    problem = PeriodicOrbitProblem(decay, [0.0], 2 * np.pi)
    with pytest.raises(ValueError, match="guess: an orbit with states"):
        problem.solve(guess=other)


# ---- issue #15: period and sizes checked against f, CasADi quiet, a wall-clock guard -------
def duffing(t, x, p):
    return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + 0.3 * ca.cos(1.2 * t)]


DUFFING_T = 2 * np.pi / 1.2


@pytest.mark.parametrize("factor", [1.3, 0.5, 1.0 + 1e-4])
def test_period_not_of_the_forcing_refused(factor):
    """Before: 'converged' to residual 1e-11 on a non-orbit, with multipliers."""
    with pytest.raises(ValueError, match=r"period: f is not periodic with period = .*"
                       r"multiple of it"):
        find_periodic_orbit(duffing, [0.1, 0.0], factor * DUFFING_T)


def test_subharmonic_and_autonomous_periods_accepted():
    one = find_periodic_orbit(duffing, [0.1, 0.0], DUFFING_T)
    two = find_periodic_orbit(duffing, [0.1, 0.0], 2 * DUFFING_T)  # the same orbit, twice
    np.testing.assert_allclose(two.x0, one.x0, atol=1e-8)
    np.testing.assert_allclose(np.sort_complex(two.multipliers),
                               np.sort_complex(one.multipliers ** 2), atol=1e-7)
    # autonomous f: periodic with any period (here the van der Pol cycle, its period free)
    vdp = find_periodic_orbit(
        lambda t, x, p: [p["T"] * x[1], p["T"] * ((1 - x[0] ** 2) * x[1] - x[0])],
        [2.0, 0.0], 1.0, params={"T": 6.6}, point_conditions=[lambda x, p: x[1]])
    assert vdp.params["T"] == pytest.approx(6.6632868593, rel=1e-8)


@pytest.mark.parametrize("f, x0, kwargs, match", [
    (duffing, [0.1], {}, r"x0: f reads x\[1\], so it has at least 2 states, but x0 has 1 "
     r"entry"),
    (duffing, [0.1, 0.0, 0.0], {}, r"x0: has 3 entries but f returns 2 values"),
    (lambda t, x, p: [x[1], -x[0] + p[1] * ca.cos(t)], [0.1, 0.0],
     dict(params=[0.3], mean_conditions=[lambda t, x, p: x[0]]),
     r"params: f reads p\[1\], so it has at least 2 parameters, but 1 parameter\(s\) are "
     r"given"),
    (lambda t, x, p: [x[1], -0.2 * x[1] - x[0] + p["F"] * ca.cos(t)], [0.1, 0.0],
     dict(fixed={"G": 0.3}), r"params: f reads p\['F'\], which is neither a free parameter"),
    (duffing, [0.1, 0.0], dict(params=[0.0], mean_conditions=[lambda t, x, p: x[2]]),
     r"x0: mean_conditions\[0\] reads x\[2\]"),
])
def test_sizes_checked_against_f(f, x0, kwargs, match):
    """Before: an x0 too short was blamed on f ('calling it on CasADi symbols failed')."""
    with pytest.raises(ValueError, match=match):
        find_periodic_orbit(f, x0, DUFFING_T if f is duffing else 2 * np.pi, **kwargs)


def blow_up(t, x, p):
    return [x[0] ** 2 + 1 + ca.cos(t)]


def test_casadi_output_only_on_request(capsys):
    """Before: about 10,000 lines of CVODES warnings and failed-call inputs on stderr."""
    with pytest.raises(ShootingError, match="integrator failed"):
        find_periodic_orbit(blow_up, [1.0], 2 * np.pi)
    out, err = capsys.readouterr()
    assert out == "" and err == ""
    with pytest.raises(ShootingError, match="integrator failed"):
        find_periodic_orbit(blow_up, [1.0], 2 * np.pi, verbose=True)
    out, err = capsys.readouterr()
    assert err.count("\n") > 100 and "Input 0 (x0)" in err
    assert "Newton" not in out  # no iteration before the failure


def test_progress_and_iteration_limit():
    lines = []
    problem = PeriodicOrbitProblem(duffing, [1.5, 0.0], DUFFING_T, progress=lines.append)
    orbit = problem.solve()
    assert lines[0].startswith("Newton 0: ‖G‖∞ = ") and len(lines) == orbit.iterations + 1
    limited = PeriodicOrbitProblem(duffing, [1.5, 0.0], DUFFING_T, max_iter=1)
    with pytest.raises(ShootingError, match=r"no convergence in 1 Newton iterations") as info:
        limited.solve(fallback=False)
    assert info.value.residuals.size == 2
    with pytest.raises(ValueError, match="max_iter: expected a positive integer"):
        PeriodicOrbitProblem(duffing, [1.5, 0.0], DUFFING_T, max_iter=0)
    with pytest.raises(ValueError, match="max_time: expected a positive number"):
        PeriodicOrbitProblem(duffing, [1.5, 0.0], DUFFING_T, max_time=-1.0)


@pytest.mark.parametrize("bounded", [False, True])
def test_wall_clock_guard_raises_with_history(bounded):
    kwargs = dict(params={"c": 0.0}, mean_conditions=[lambda t, x, p: x[0] - 0.2])
    if bounded:
        kwargs["bounds"] = {"c": (-1.0, 1.0)}

    def f(t, x, p):
        return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["c"] + 0.3 * ca.cos(1.2 * t)]

    with pytest.raises(ShootingError, match=r"time limit reached .*max_time = 1e-06 s") as info:
        find_periodic_orbit(f, [1.5, 0.0], DUFFING_T, max_time=1e-6, **kwargs)
    assert "raise max_time" in info.value.hint
    if not bounded:  # Newton evaluated the guess before the limit was tested
        assert info.value.residuals.size == 1 and info.value.residual > 1e-3
    # with time enough, the same problem converges
    orbit = find_periodic_orbit(f, [1.5, 0.0], DUFFING_T, max_time=60.0, **kwargs)
    assert orbit.residual < 1e-10


def test_period_checked_again_when_fixed_parameters_change():
    """A re-solve (or continuation) in the forcing frequency breaks periodicity: refused."""
    problem = PeriodicOrbitProblem(
        lambda t, x, p: [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + 0.3 * ca.cos(p["w"] * t)],
        [0.1, 0.0], DUFFING_T, fixed={"w": 1.2})
    orbit = problem.solve()
    with pytest.raises(ValueError, match=r"period: f is not periodic with period = 5\.23599 "
                       r"with fixed = \{'w': 1\.3\}"):
        problem.solve(guess=orbit, fixed={"w": 1.3})
    assert problem.solve([0.0, 0.0], fixed={"w": 2.4}).residual < 1e-10  # T/2-periodic


def test_wall_clock_restores_the_handler_when_the_alarm_rings_during_cleanup(monkeypatch):
    """A ring between the end of the body and the cancelling of the timer leaves no timer."""
    import signal
    import time

    from periodic_flight.shooting import _newton

    real = signal.setitimer
    rings = []

    def late_ring(which, seconds, interval=0.0):
        if seconds == 0.0 and not rings:  # the alarm rings just as cleanup starts
            rings.append(1)
            raise _newton.Deadline
        return real(which, seconds, interval)

    previous = signal.getsignal(signal.SIGALRM)
    monkeypatch.setattr(_newton.signal, "setitimer", late_ring)
    with _newton.wall_clock(time.monotonic() + 60.0):
        pass
    assert rings == [1]
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    assert signal.getsignal(signal.SIGALRM) is previous


def test_a_slow_evaluation_ends_newton_with_its_history(monkeypatch):
    """max_eval_time: the result keeps the iterate and residuals reached before the slow call."""
    import time

    from periodic_flight.shooting import _newton

    calls = []

    def evaluate(fun, z, c):
        calls.append(1)
        if len(calls) >= 2:
            time.sleep(0.05)  # the second evaluation is slow
        G = np.array([z[0] ** 3 - 8.0])
        return [G.reshape(-1, 1), np.array([[3.0 * z[0] ** 2]])]

    monkeypatch.setattr(_newton, "evaluate", evaluate)
    res = _newton.newton(None, None, np.array([1.0]), None, 1e-12, eval_time=0.01)
    assert res.reason.startswith("time limit of one integration (0.01 s)")
    assert not res.converged
    assert res.history == [7.0] and res.z.tolist() == [1.0]  # the guess, evaluated
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_max_eval_time_error_names_its_own_limit():
    def f(t, x, p):
        return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + 0.3 * ca.cos(1.2 * t)]

    problem = PeriodicOrbitProblem(f, [1.5, 0.0], DUFFING_T)
    with pytest.raises(ShootingError, match="time limit of one integration") as info:
        problem.solve(max_eval_time=1e-6, fallback=False)
    assert "max_eval_time" in info.value.hint and "raise max_time" not in info.value.hint
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


# ---- ShootingError.reason: how the solve failed, machine-readable ---------------------------
def _mean_never_zero(**kwargs):
    # x' = -x + c + cos t with the condition mean(x² + 1) = 0, which no c satisfies
    return PeriodicOrbitProblem(lambda t, x, p: [-x[0] + p["c"] + ca.cos(t)], [0.0], 2 * np.pi,
                                params={"c": 0.0},
                                mean_conditions=[lambda t, x, p: x[0] ** 2 + 1], **kwargs)


def _jump_at_half():
    # mean condition c - 1 for c ≤ 1/2 but c + 10 above: from c = 1/2 every step along the
    # Newton direction lands on the upper piece and raises the residual
    return PeriodicOrbitProblem(
        lambda t, x, p: [-x[0] + ca.cos(t)], [0.0], 2 * np.pi, params={"c": 0.0},
        mean_conditions=[lambda t, x, p: ca.if_else(p["c"] > 0.5, p["c"] + 10, p["c"] - 1)])


FAILING_SOLVES = {
    ShootingError.MAX_ITER: lambda: PeriodicOrbitProblem(
        duffing, [1.5, 0.0], DUFFING_T, max_iter=1).solve(fallback=False),
    ShootingError.STALLED: lambda: _mean_never_zero().solve(fallback=False),
    ShootingError.LINE_SEARCH: lambda: _jump_at_half().solve(fallback=False),
    # undamped x'' + x = cos 2t: a family of 2π-periodic orbits, none isolated
    ShootingError.SINGULAR: lambda: find_periodic_orbit(
        lambda t, x, p: [x[1], -x[0] + ca.cos(2 * t)], [0.3, 0.0], 2 * np.pi),
    # x' = x² blows up at t = 1/2 from x = 2
    ShootingError.INTEGRATION_FAILED: lambda: find_periodic_orbit(
        lambda t, x, p: [x[0] ** 2], [2.0], 1.0),
    ShootingError.STEP_ERROR: lambda: find_periodic_orbit(
        lambda t, x, p: [-x[0] + ca.fabs(ca.sin(3 * t))], [0.0], 2 * np.pi, integrator="rk",
        integrator_options={"steps": 2}),
    ShootingError.IPOPT: lambda: _mean_never_zero(bounds={"c": (-1.0, 1.0)}).solve(),
    ShootingError.TIME_LIMIT: lambda: PeriodicOrbitProblem(
        duffing, [1.5, 0.0], DUFFING_T, max_time=1e-6).solve(),
    ShootingError.EVAL_TIME_LIMIT: lambda: PeriodicOrbitProblem(
        duffing, [1.5, 0.0], DUFFING_T).solve(max_eval_time=1e-6, fallback=False),
}


@pytest.mark.parametrize("reason", list(FAILING_SOLVES))
def test_each_failure_mode_has_its_reason(reason):
    with pytest.raises(ShootingError) as info:
        FAILING_SOLVES[reason]()
    err = info.value
    assert err.reason == reason
    assert err.timed_out == (reason in ("time_limit", "eval_time_limit"))
    assert err.hint  # every solver failure says what to change


def test_newton_then_ipopt_failure_reports_ipopt_unless_singular():
    # x'' + x = cos t, forced at resonance: no periodic orbit at all. Newton's line search
    # fails, the ipopt fallback finds the problem infeasible
    with pytest.raises(ShootingError, match="Newton: .*; ipopt: ") as info:
        find_periodic_orbit(lambda t, x, p: [x[1], -x[0] + ca.cos(t)], [0.0, 0.0], 2 * np.pi)
    assert info.value.reason == ShootingError.IPOPT


def test_continuation_reasons_fold_and_corrector_failed():
    problem = PeriodicOrbitProblem(duffing_in_F, [0.05, 0.0], DUFFING_T, fixed={"F": 0.05},
                                   integrator="rk")
    with pytest.raises(ShootingError, match="fold") as info:
        continue_periodic_orbit(problem, "F", np.linspace(0.05, 0.3, 26))
    assert info.value.reason == ShootingError.FOLD
    assert info.value.branch.reason == ShootingError.FOLD
    # x' = -x + F cos t, shifted by 5 once F > 1: every corrector step past F = 1 jumps, the
    # only multiplier e^{-2π} is far from +1 (no fold)
    jump = PeriodicOrbitProblem(
        lambda t, x, p: [-x[0] + p["F"] * ca.cos(t) + ca.if_else(p["F"] > 1, 5, 0)], [0.0],
        2 * np.pi, fixed={"F": 0.0})
    branch = continue_periodic_orbit(jump, "F", [0.0, 0.5, 1.0, 1.5], throw=False)
    assert not branch.complete and branch.reason == ShootingError.CORRECTOR_FAILED
    assert branch.reached[-1] == 1.0
    # a failure at the first value keeps that solve's reason
    blow = PeriodicOrbitProblem(lambda t, x, p: [p["a"] * x[0] ** 2], [2.0], 1.0,
                                fixed={"a": 1.0})
    with pytest.raises(ShootingError, match="no orbit at the first value") as info:
        continue_periodic_orbit(blow, "a", [1.0, 1.1])
    assert info.value.reason == ShootingError.INTEGRATION_FAILED


def duffing_in_F(t, x, p):
    return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["F"] * ca.cos(1.2 * t)]


def test_reason_default_validation_pickle_and_copy():
    import copy
    import pickle

    plain = ShootingError("plain")
    assert plain.reason == ShootingError.FAILED == "failed" and not plain.timed_out
    assert set(ShootingError.REASONS) == (set(FAILING_SOLVES)
                                          | {"fold", "corrector_failed", "failed"})
    with pytest.raises(ValueError, match="reason: expected one of"):
        ShootingError("x", reason="no_such_reason")
    with pytest.raises(ShootingError) as info:
        FAILING_SOLVES[ShootingError.STALLED]()
    err = info.value
    for back in (pickle.loads(pickle.dumps(err)), copy.copy(err), copy.deepcopy(err)):
        assert type(back) is ShootingError and back.reason == ShootingError.STALLED
        assert back.message == err.message and str(back) == str(err)
        np.testing.assert_array_equal(back.residuals, err.residuals)
        assert back.hint == err.hint
