"""Benchmark of a complete quasi-steady flight analysis of the dronefly against scipy.

Analysis: :func:`~periodic_flight.flight.trim`, :func:`~periodic_flight.flight.linearize`,
the Floquet analysis ``sys.floquet()`` of the LTP model and
:func:`~periodic_flight.flight.averaged_model`, timed *cold* (a fresh ``FlightModel``, the
CasADi functions built on the way) and *warm* (the same model analysed again). The trim alone is
also timed as ``PeriodicOrbitProblem(...).solve()`` from the guess of :func:`hover_problem`
(construction and re-solve reported apart).

Baseline (scipy only, the same right-hand side ``hp.f`` evaluated numerically): the shooting
function ``G(x0, p) = (x(1) - x0, ∫₀¹ (u, w, θ) dt)`` by ``scipy.integrate.solve_ivp(LSODA,
rtol=atol=1e-12)`` (the fastest of DOP853, RK45, LSODA on one G here) with the quadratures as
extra states, solved by ``scipy.optimize.fsolve`` (MINPACK hybrd, finite-difference Jacobian)
from the same guess, ``xtol=1e-13``; its ‖G‖∞ is reported (target 1e-10). Targets of the
issue: analysis ≤ 5 s cold, ≤ 1 s warm, trim ≥ 10x faster than the baseline. Run with
``python benchmarks/bench_flight.py``; :func:`run` returns the rows. ``python
benchmarks/bench_flight.py --stages INSECT`` (:func:`analyze_stages`) prints the stage and
figure times of ``analyze`` with a same-run baseline of the work the "Faster analyze" change
removed.
"""

from __future__ import annotations

import io
import math
import sys
import time
import warnings

import casadi as ca
import numpy as np
from _rows import print_rows, row
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from periodic_flight.aero import QuasiSteady
from periodic_flight.flight import (
    FlightModel,
    averaged_model,
    hover_problem,
    linearize,
    load_insect,
    trim,
)
from periodic_flight.shooting import PeriodicOrbitProblem

INSECT = "dronefly"
TOL = 1e-10


def fresh_model(insect: str = INSECT) -> FlightModel:
    """A new model with quasi-steady aerodynamics (nothing cached), the dronefly by default."""
    return FlightModel(load_insect(insect), QuasiSteady())


def analysis(model: FlightModel) -> dict:
    """Trim, LTP model, Floquet exponents and averaged LTI model; seconds per step."""
    times, out = {}, {}
    for step, fn in (("trim", lambda: trim(model)),
                     ("linearize", lambda: linearize(model, out["trim"])),
                     ("floquet", lambda: out["linearize"].floquet()),
                     ("averaged_model", lambda: averaged_model(model, out["trim"]))):
        t0 = time.perf_counter()
        out[step] = fn()
        times[step] = time.perf_counter() - t0
    return {"times": times, **out}


# ---- baseline: fsolve on a solve_ivp shooting function ----------------------------------
def scipy_trim(hp, method="LSODA", rtol=1e-12):
    """fsolve on G(z) by solve_ivp; returns (z, ‖G‖∞, G evaluations)."""
    calls = [0]

    def rhs(t, y, p):
        x = y[:4]
        dx = np.asarray(hp.f(t, x, p), dtype=float).ravel()
        return np.concatenate([dx, [x[0], x[1], x[3]]])  # g = (u, w, θ)

    def shooting(z):
        calls[0] += 1
        x0, p = z[:4], z[4:]
        sol = solve_ivp(rhs, (0.0, hp.period), np.concatenate([x0, np.zeros(3)]),
                        method=method, rtol=rtol, atol=rtol, args=(p,))
        end = sol.y[:, -1]
        return np.concatenate([end[:4] - x0, end[4:] / hp.period])

    z0 = np.concatenate([hp.x0, hp.p0])
    with warnings.catch_warnings():  # "not making good progress" at the noise floor of G
        warnings.simplefilter("ignore", RuntimeWarning)
        z = fsolve(shooting, z0, xtol=1e-13)
    residual = float(np.max(np.abs(shooting(z))))
    return z, residual, calls[0]


def _direct_problem(hp):
    def f(t, x, p):
        return hp.f(t, x, ca.vertcat(*[p[name] for name in hp.free]))

    def g(t, x, p):
        return hp.g(t, x, ca.vertcat(*[p[name] for name in hp.free]))

    return PeriodicOrbitProblem(f, hp.x0, hp.period, params=dict(zip(hp.free, hp.p0)),
                                mean_conditions=[g], tol=TOL, names=list(hp.states))


def run(repeat: int = 2) -> list[dict]:
    """Cold, warm and direct-solve times; the scipy baseline once (it takes tens of seconds)."""
    rows = []
    # ---- ours, cold: a fresh model, every CasADi function built on the way ---------------
    t0 = time.perf_counter()
    model = fresh_model()
    build_model = time.perf_counter() - t0
    cold = analysis(model)
    cold_total = build_model + sum(cold["times"].values())
    warm = [analysis(model) for _ in range(repeat)]
    best = min(warm, key=lambda a: sum(a["times"].values()))
    warm_total = sum(best["times"].values())
    tr = best["trim"]
    angles = {k: tr.params_deg[k] for k in tr.free}
    # ---- ours, the shooting problem directly ----------------------------------------------
    hp = hover_problem(model)
    t0 = time.perf_counter()
    problem = _direct_problem(hp)
    construct = time.perf_counter() - t0
    solves = []
    for _ in range(repeat + 1):
        t0 = time.perf_counter()
        orbit = problem.solve()
        solves.append(time.perf_counter() - t0)
    # ---- baseline -------------------------------------------------------------------------
    t0 = time.perf_counter()
    z, base_res, calls = scipy_trim(hp)
    base = time.perf_counter() - t0
    dalpha = max(abs(math.degrees(z[4 + i]) - angles[k]) for i, k in enumerate(hp.free))
    # two algorithms for the exponents: the shooting factors (variational equations along
    # the orbit) and the LTP core's Floquet analysis of A(t)
    rho_shoot = np.sort_complex(tr.orbit.exponents)
    rho_ltp = np.sort_complex(best["floquet"].exponents)
    drho = float(np.max(np.abs(rho_shoot - rho_ltp)))

    def steps(a):
        return ", ".join(f"{k} {v:.2f}" for k, v in a["times"].items())

    rows.append(row(
        "scipy fsolve + solve_ivp(LSODA) trim", base, "s",
        note=(f"the baseline of the trim rows below; ‖G‖∞ {base_res:.1e} after {calls} G "
              f"evaluations (FD Jacobians); max |Δangle| vs ours {dalpha:.1e} deg")))
    rows.append(row(
        "analysis cold (model + trim, linearize, floquet, averaged)", cold_total, "s",
        target=5.0, target_note="issue target: ≤ 5 s cold",
        note=f"no baseline; model {build_model:.2f} s, {steps(cold)} s; |Δρ| shooting vs "
             f"LTP Floquet {drho:.1e}"))
    rows.append(row(
        "analysis warm (same model again)", warm_total, "s", target=1.0,
        target_note="issue target: ≤ 1 s warm", note=f"no baseline; {steps(best)} s"))
    for label, t_ours, res in (("trim cold", cold["times"]["trim"], cold["trim"]),
                               ("trim warm", best["times"]["trim"], tr),
                               ("PeriodicOrbitProblem.solve", min(solves), None)):
        rows.append(row(
            f"{label} vs scipy baseline", t_ours, "s", baseline=base, target=base / 10,
            target_note="issue target: ≥ 10x faster than the scipy baseline "
                        "(target = baseline / 10)",
            note=(f"{res.iterations} Newton iterations, ‖G‖∞ {res.residual:.1e}"
                  if res is not None else
                  f"construction {construct:.2f} s, first solve {solves[0]:.2f} s, "
                  f"{orbit.iterations} Newton iterations, ‖G‖∞ {orbit.residual:.1e}")))
    rows.append(row("trim angles (deg)", angles["alpha_d"], "deg",
                    note=", ".join(f"{k} {v:.8f}" for k, v in angles.items())))
    rows += analyze_command()
    return rows


def analyze_command(insects=("dronefly", "hawkmoth")) -> list[dict]:
    """The whole ``periodic-flight analyze`` (disturbances, Bode, figures, files) per insect."""
    import tempfile

    import matplotlib

    matplotlib.use("Agg")
    from periodic_flight.flight import analyze

    rows = []
    for name in insects:
        t0 = time.perf_counter()
        an = analyze(name)
        with tempfile.TemporaryDirectory() as out:
            an.write(out)
        total = time.perf_counter() - t0
        stages = ", ".join(f"{k} {v:.1f}" for k, v in an.timing_s.items() if k != "total")
        rows.append(row(
            f"analyze {name} (everything, figures and files)", total, "s", target=60.0,
            target_note="issue target: ≤ 60 s",
            note=f"no baseline; {stages} s; {an.hover_note}"))
    return rows


def analyze_stages(insect: str = "hawkmoth", points: int = 101) -> list[dict]:
    """Stage times of ``analyze`` and of each figure, with a same-run baseline of main's work.

    The stages are ``FlightAnalysis.timing_s`` and, per figure, its construction and its
    ``savefig`` (PNG, dpi 110, as :meth:`FlightAnalysis.write`). Baseline, replayed in the same
    process on the same analysis: what ``analyze`` did before the "Faster analyze" change and
    does no more: the Floquet decomposition computed three times (``sys.floquet()`` and once
    more in each of the stability and disturbance stages) instead of once, and the mode-shape
    figure propagating the state transition over the period once per mode instead of once.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from periodic_flight.flight import analyze
    from periodic_flight.ltp import floquet

    t0 = time.perf_counter()
    an = analyze(insect)
    total = time.perf_counter() - t0
    rows = [row(f"{insect}: analyze {k}", v, "s") for k, v in an.timing_s.items()
            if k != "total"]
    rows.append(row(f"{insect}: analyze (no figures)", total, "s", note=an.hover_note))
    figure_total = 0.0
    for stem, make in (("orbit", lambda: an.trim.plot().figure),
                       ("stability", lambda: an.stability.plot().figure),
                       ("floquet_modes", lambda: an.stability.floquet.plot().figure)):
        t0 = time.perf_counter()
        fig = make()
        t1 = time.perf_counter()
        fig.savefig(io.BytesIO(), format="png", dpi=110)
        t2 = time.perf_counter()
        plt.close(fig)
        figure_total += t2 - t0
        rows.append(row(f"{insect}: figure {stem}", t2 - t0, "s",
                        note=f"construction {t1 - t0:.2f} s, savefig {t2 - t1:.2f} s"))
    for stem, fig in an.figures().items():  # the others (the three above again: cheap now)
        if stem in ("orbit", "stability", "floquet_modes"):
            plt.close(fig)
            continue
        t0 = time.perf_counter()
        fig.savefig(io.BytesIO(), format="png", dpi=110)
        figure_total += time.perf_counter() - t0
        plt.close(fig)
    rows.append(row(f"{insect}: all figures (construction + savefig)", figure_total, "s",
                    target=3.0, target_note="issue 14 item 5: ≤ 3 s", note="no baseline"))
    # ---- same-run baseline: the work removed --------------------------------------------
    fd = an.stability.floquet
    t = np.linspace(0.0, fd.period, points)
    modes = range(len(fd.exponents))
    t0 = time.perf_counter()
    for _ in range(2):
        floquet(an.sys)
    refloquet = time.perf_counter() - t0
    fresh = floquet(an.sys)
    t0 = time.perf_counter()
    for j in modes:
        fresh.__dict__.pop("_transition_cache", None)  # main: one propagation per mode
        fresh.mode(j, t)
    per_mode = time.perf_counter() - t0
    fresh.__dict__.pop("_transition_cache", None)
    t0 = time.perf_counter()
    for j in modes:
        fresh.mode(j, t)
    shared = time.perf_counter() - t0
    rows.append(row(f"{insect}: Floquet decompositions removed (2 of 3)", 0.0, "s",
                    baseline=refloquet,
                    note=f"baseline: main computed them again, {refloquet:.2f} s saved "
                         "(ratio 0: the work is gone)"))
    rows.append(row(f"{insect}: mode shapes on {points} points, all modes", shared, "s",
                    baseline=per_mode,
                    note=f"baseline: main (one propagation per mode) {per_mode:.2f} s"))
    return rows


def nearest_speed(insect: str = "hawkmoth") -> list[dict]:
    """CPU time of the "Analyze and figure speed" changes against their old form, same process.

    The first Newton solve of the unchanged trim with the quick stall test (3) and with the
    old one (6); the max weight fraction λ* with the right-hand side's common subexpressions
    merged (``casadi.cse``) and without (``cse`` patched to the identity), and the two λ*
    (they agree to round-off amplified to the integration tolerance); ``save_png`` (one draw)
    against ``savefig`` of the same figures (identical pixels). CPU time
    (:func:`time.process_time`), the machine being shared.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from periodic_flight.flight import analyze, max_weight_fraction
    from periodic_flight.flight._hover import STANDARD_FREE, orbit_problem
    from periodic_flight.flight._report import FIGURE_DPI, save_png
    from periodic_flight.flight._shooting_trim import QUICK_STALL, held_body_guess
    from periodic_flight.shooting import ShootingError

    rows = []

    def cpu(fun):
        t0 = time.process_time()
        out = fun()
        return time.process_time() - t0, out

    model = fresh_model(insect)
    fixed = {k: float(v) for k, v in model.parameters().items() if k not in STANDARD_FREE}
    x_guess, guess = held_body_guess(model, STANDARD_FREE, fixed)
    prob = orbit_problem(model)

    def first_newton(stall):
        try:
            prob.solve(x_guess, params=guess, fixed=fixed, fallback=False, stall=stall)
        except ShootingError as exc:
            return exc.residuals.size
        return 0

    first_newton(1)  # builds the functions (not timed)
    old, n_old = cpu(lambda: first_newton(None))
    new, n_new = cpu(lambda: first_newton(QUICK_STALL))
    rows.append(row(f"{insect}: first Newton solve, stall {QUICK_STALL} vs 6", new, "s",
                    baseline=old,
                    note=f"baseline: stall 6; {n_new} vs {n_old} iterations (0: converged)"))
    real = ca.cse
    try:
        ca.cse = lambda e: e
        old, (lam_old, _) = cpu(lambda: max_weight_fraction(fresh_model(insect)))
    finally:
        ca.cse = real
    new, (lam_new, _) = cpu(lambda: max_weight_fraction(fresh_model(insect)))
    rows.append(row(f"{insect}: max weight fraction, cse vs plain", new, "s", baseline=old,
                    note=f"baseline: without casadi.cse; λ* {lam_new:.12f} vs {lam_old:.12f} (rel "
                          f"{abs(lam_new - lam_old) / lam_old:.1e})"))
    an = analyze("dronefly", disturbances=("a",), bode=False)
    figs = {"orbit": lambda: an.trim.plot().figure,
            "disturbance_a": lambda: an.disturbances["a"].plot().figure}
    for stem, make in figs.items():
        times = {}
        for how, save in (("savefig", lambda f: f.savefig(io.BytesIO(), format="png",
                                                          dpi=FIGURE_DPI)),
                          ("save_png", lambda f: save_png(f, io.BytesIO()))):
            fig = make()
            times[how], _ = cpu(lambda save=save, fig=fig: save(fig))
            plt.close(fig)
        rows.append(row(f"dronefly: figure {stem}, save_png vs savefig", times["save_png"],
                        "s", baseline=times["savefig"],
                        note="baseline: savefig of the same figure; same pixels"))
    return rows


if __name__ == "__main__":
    # python benchmarks/bench_flight.py [--stages INSECT | --nearest INSECT]
    if sys.argv[1:2] == ["--stages"]:
        rows = analyze_stages(sys.argv[2])
    elif sys.argv[1:2] == ["--nearest"]:
        rows = nearest_speed(sys.argv[2] if len(sys.argv) > 2 else "hawkmoth")
    else:
        rows = run()
    print_rows(rows)
