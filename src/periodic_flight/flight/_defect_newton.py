r"""Newton steps of the defect-correction trim with the numeric model's own Jacobian (§8).

The plain defect correction (:mod:`._defect_trim`) converges at the rate
‖1 − J_base⁻¹ J_num‖ and diverges when the base model's derivatives are too far from the
numeric model's; Broyden steps seeded with the base model's Jacobian can stall (the hawkmoth
with the vortex lattice, docs/trim.rst). These steps take both the derivatives that matter from
the numeric model instead: those in the body motion along the orbit (which shape the orbit)
and those of the trim residual in the 7 trim unknowns.

The tables
    A correction table is ``ΔL(t) + D(t)(x − x_ref(t))`` (SI): the loads' difference
    ``L_num − L_base`` along a reference orbit x_ref, and ``D = ∂L_num/∂x − ∂L_base/∂x``
    (u, w, q; the ±Δ central differences of flight-model §9, six runs of the numeric model and
    of the base model along x_ref). With D, the corrected model ``base + table`` has the numeric
    model's loads on x_ref and its derivatives there, so the orbit it gives near x_ref responds
    to a change of the unknowns as the numeric model's would. D is measured afresh at every
    point where the Jacobian is.

The 7-dimensional root problem
    With the unknowns z = (x(0), p) of the hover (x(0) = (u, w, q, θ)(0) in the units of §5,
    p the free kinematic parameters in rad) and a table, let

    * x_z(t): one wingbeat of the equations of ``base + table`` from x(0) with the
      kinematics p, made periodic by removing its drift, x_z(t) − t (x_z(1) − x_z(0)) (t in
      wingbeats);
    * the new table: ``L_num − L_base`` along x_z (one numeric run), D kept, x_ref = x_z;
    * ρ(z) = (x̃(1) − x̃(0), ∫₀¹ ũ dt, ∫₀¹ w̃ dt, ∫₀¹ θ̃ dt), x̃ one wingbeat of ``base + new
      table`` from x(0) with p: the numeric trim residual as a vector (its largest magnitude
      is ``r``).

    ρ(z) = 0 says that z is the hover of the base model corrected by the numeric loads along
    x_z. Each step is Newton's,

        J_ij = (ρ_i(z + h_j e_j) − ρ_i(z)) / h_j,   z ← z − λ J⁻¹ ρ(z),

    with one-sided differences (h = ``NumericOptions.delta`` for u, w, q and
    ``parameter_step`` for θ and the kinematic parameters): ρ at z with the new D and seven
    one-sided runs, eight numeric runs in one ``loads_many`` call (the vortex lattice restarts
    them from the periodic flow of x_z, so their differences carry no transient), after the
    six ±Δ runs of D; then at least one trial run. λ = 1, halved while the trial does not lower r
    (at most four times). A trial's orbit is integrated with the table the Jacobian was
    measured with, so that the step is Newton's for the function the Jacobian belongs to;
    the trial's own numeric run then gives the next table.

Ending
    Once a step gives r below ``trim_tol``/10, the corrected base model (the loads' table
    without D, as in every iteration of the defect correction) is trimmed from that point,
    and the numeric run on its orbit gives the residual that is returned: the orbit returned
    is the one the last numeric run was made on, and its residual has the definition of
    :func:`~periodic_flight.flight._defect_trim.numeric_trim_residual`. If that residual is not
    below ``trim_tol`` the steps go on from there.

Measured (dronefly, the numeric quasi-steady stand-in of the tests, base 0.25 × it, so the
plain iteration's residual triples per step): 5.5·10⁻⁴ at the start of the steps, 8.1·10⁻⁶,
2.2·10⁻⁸, and 7.8·10⁻⁸ after the polishing trim (``trim_tol`` 10⁻⁶); without D (the
orbit shaped by the base model) 4.7·10⁻⁶, 9.1·10⁻⁷, 1.0·10⁻⁸ for the base 0.45 ×, and for the
hawkmoth with the vortex lattice only about 20 % per step. The hawkmoth: docs/trim.rst.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..aero import check_loads, delta_vector
from ._corrected import CorrectedAero
from ._eom import FlightModel
from ._options import NumericOptions
from ._runs import orbit_samples, run_many
from ._shoot import shoot
from ._trim_result import TrimError

__all__ = ["newton_steps"]

#: A step ending below this fraction of ``trim_tol`` is polished by a trim of the base model.
POLISH = 0.1
#: The step is halved at most this many times.
HALVINGS = 4


@dataclass(frozen=True, eq=False)
class _Table:
    """A correction ``ΔL(t) + D(t)(x − x_ref(t))`` (SI): loads, x_ref (n, 3), D (n, 3, 3)."""

    loads: np.ndarray
    reference: np.ndarray
    derivatives: np.ndarray


@dataclass(frozen=True, eq=False)
class _Point:
    """One numeric evaluation at z: its orbit's samples (SI), run, new table, residual."""

    z: np.ndarray
    table: _Table
    x: np.ndarray
    xdot: np.ndarray
    new: _Table
    rho: np.ndarray
    r: float


def newton_steps(model: FlightModel, base, phase, free, params, start, *,
                 polish: Callable, options: NumericOptions, history: list, say: Callable):
    """Newton steps from ``start`` until the polished trim's residual is below ``trim_tol``.

    Parameters
    ----------
    model : FlightModel
        The numeric model.
    base : AeroModel
        The symbolic base model.
    phase : (n,) ndarray
        The samples of the tables.
    free : tuple of str
        The free kinematic parameters.
    params : mapping
        All kinematic parameters (rad); the fixed ones are kept.
    start : tuple
        ``(trim, new)``: a trim of the corrected base model to start from (one that the
        defect correction measured) and the new table (n, 3) of its numeric run (SI).
    polish : callable
        ``polish(table, x0, params, k) -> (trim, numeric, new, r)``: the defect correction's
        iteration (trim of ``base + table`` from the guess, numeric run on its orbit).
    options : NumericOptions
    history : list
        Residuals so far; each numeric evaluation's is appended (the Jacobian's runs are not).
    say : callable
        Progress.

    Returns
    -------
    tuple
        ``(trim, numeric, new, table, x0, params)``: the polished trim, its numeric loads and
        new table, and what it was trimmed with and from.

    Raises
    ------
    TrimError
        If the halved step still raises the residual, or after ``max_iter`` evaluations.
    """
    name, insect = model.aero.name, model.insect.name
    sc = model.scales
    free = tuple(free)
    m = len(free)
    steps = np.concatenate([delta_vector(options.delta),
                            np.full(1 + m, options.parameter_step)])
    d_si = options.delta_si(sc)
    n = phase.size

    def full(z):
        return dict(params, **{k: float(v) for k, v in zip(free, z[4:])})

    def corrected(table: _Table) -> FlightModel:
        return FlightModel(model.insect, CorrectedAero.from_samples(
            base, phase, table.loads, sc.time, options.interpolation,
            orbit=table.reference, derivatives=table.derivatives), gravity=model.gravity)

    def evaluate(zs, table: _Table) -> list[_Point]:
        """Numeric runs along x_z of each z (one ``loads_many`` call), their residuals."""
        model_c = corrected(table)
        calls = []
        for z in zs:
            o = shoot(model_c, free, params, z[:4], z[4:], phase=phase)
            drift = o["periodicity"]  # made periodic: x - t (x(1) - x(0))
            x, xdot = o["x"] - phase[:, None] * drift, o["xdot"] - drift
            calls.append((model.wing_motion(full(z)), sc.time * phase, x * sc.state,
                          xdot * sc.state / sc.time))
        out = []
        for z, call, numeric in zip(zs, calls, run_many(model, calls, options)):
            loads = numeric - check_loads(base.loads_numeric(*call), n, base.name)
            new = _Table(loads, call[2][:, :3], table.derivatives)
            res = shoot(corrected(new), free, params, z[:4], z[4:])
            out.append(_Point(np.asarray(z, float), table, call[2], call[3], new,
                              np.concatenate([res["periodicity"], res["means"]]),
                              res["residual"]))
        return out

    def measured(tr, new) -> _Point:
        """The point of a trim the defect correction ran the numeric model on (no new run)."""
        _, x, xdot = orbit_samples(model, tr, phase)
        z = np.concatenate([np.asarray(tr.x0, float), [tr.params[k] for k in free]])
        table = _Table(np.asarray(new, float), x[:, :3], np.zeros((n, 3, 3)))
        res = shoot(corrected(table), free, params, z[:4], z[4:])
        # (its orbit came from the trim, not from a table: ``table`` is the new one, unused)
        return _Point(z, table, x, xdot, table,
                      np.concatenate([res["periodicity"], res["means"]]), res["residual"])

    def derivative_difference(point: _Point) -> np.ndarray:
        """D_num − D_base (n, 3, 3) along the point's orbit, by ±Δ runs of both models."""
        wing = model.wing_motion(full(point.z))
        tabs = [aero.tabulate(wing, phase, point.x, d_si, xdot=point.xdot,
                              executor=options.executor if aero is model.aero else None)
                for aero in (model.aero, base)]
        return tabs[0].derivatives - tabs[1].derivatives

    def jacobian(point: _Point) -> tuple[_Point, np.ndarray]:
        """The point's table with the numeric model's derivatives; ρ there and its Jacobian."""
        say(f"{insect}: derivatives of {name} along the orbit by 6 ±Δ runs; Jacobian of the "
            f"numeric trim residual by {len(steps) + 1} runs")
        table = dataclasses.replace(point.new, derivatives=derivative_difference(point))
        zs = [point.z] + [point.z + h * e for h, e in zip(steps, np.eye(len(steps)))]
        runs = evaluate(zs, table)
        J = np.column_stack([(p.rho - runs[0].rho) / h for p, h in zip(runs[1:], steps)])
        return runs[0], J

    def record(point: _Point, what: str) -> None:
        history.append(point.r)
        angles = ", ".join(f"{k}={np.degrees(v):.4f}°" for k, v in zip(free, point.z[4:]))
        say(f"{insect}: defect correction iteration {len(history)} ({what}): numeric trim "
            f"residual {point.r:.3e} ({angles})")

    def fail(why: str, hint: str = "", cause: BaseException | None = None):
        shown = np.array2string(np.asarray(history), formatter={"float_kind": "{:.3g}".format})
        raise TrimError(
            f"defect correction of {name} on {base.name}: the Newton steps with {name}'s "
            f"Jacobian {why}; residual history {shown}", history,
            hint or "raise NumericOptions.max_iter, or start from another guess "
            "(NumericOptions.start)") from cause

    def rough():
        return (f"a Newton direction that does not lower the residual even at 1/16 of its "
                f"length means that {name}'s loads are not smooth in the unknowns at the level "
                f"reached ({min(history):.2g}): trim {name} at a finer resolution, or accept a "
                f"hover to that level with NumericOptions.trim_tol above it (the CLI's "
                f"--trim-tol; it is stated in the report)")

    def check_budget():
        if len(history) >= int(options.max_iter):
            fail(f"did not reach trim_tol={options.trim_tol:g} in {len(history)} iterations")

    point = measured(*start)
    say(f"{insect}: Newton steps from the iteration of residual {point.r:.3e}")
    while True:
        check_budget()
        if point.r < POLISH * options.trim_tol:
            guess = dict(zip(free, point.z[4:]))
            tr, numeric, loads, r = polish(point.new.loads, point.z[:4], guess, len(history))
            history.append(r)
            say(f"{insect}: defect correction iteration {len(history)} (trim of the corrected "
                f"base model): numeric trim residual {r:.3e}")
            if r < options.trim_tol:
                return tr, numeric, loads, point.new.loads, point.z[:4], guess
            point = measured(tr, loads)
            continue
        point, J = jacobian(point)
        say(f"{insect}: residual {point.r:.3e} with the new table and derivatives")
        # least squares: 7 equations, 4 + (free parameters) unknowns
        dz, _, rank, _ = np.linalg.lstsq(J, -point.rho, rcond=None)
        if rank < J.shape[1]:
            fail(f"met a Jacobian of rank {rank} < {J.shape[1]} (the numeric trim residual "
                 "does not depend on every unknown)",
                 "free other kinematic parameters, or check the numeric model's loads")
        lam, error, failures = 1.0, None, 0
        for _ in range(HALVINGS + 1):
            try:
                trial = evaluate([point.z + lam * dz], point.table)[0]
            except Exception as exc:  # noqa: BLE001 - the trial fails: a shorter step
                say(f"{insect}: the Newton step λ = {lam:g} failed ({exc}); halved")
                trial, error, failures = None, exc, failures + 1
            else:
                record(trial, f"Newton step, λ = {lam:g}")
                if trial.r < point.r:
                    break
            check_budget()
            lam /= 2.0
        else:
            if failures == HALVINGS + 1:
                fail(f"failed at every length down to {2 * lam:g} of the step (last: {error})",
                     "start from another guess (NumericOptions.start), or check that the "
                     "numeric model runs along orbits near this one", error)
            fail(f"raised the residual even with the step halved to {2 * lam:g} of its length"
                 + (f" ({failures} of the trials failed; last: {error})" if failures else ""),
                 rough())
        point = trial
