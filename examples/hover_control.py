r"""Controller design on the hawkmoth hover: averaged LQR, periodic LQR, lifted LQR.

The plant is the quasi-steady hawkmoth hover (the nearest hover: the stroke amplitude raised
by about 0.17 % so that the model carries the weight), linearised along its periodic orbit
(``flight.linearize``: 4 states u/U, w/U, qT, θ; 4 inputs, the deviations of the stroke
amplitude Φ, the mean stroke angle φ̄ and the angles of attack α_d, α_u, in rad; time in
wingbeats). Three state-feedback designs, all for the cost

    J = ∫ (δxᵀ Q δx + δpᵀ R δp) dt,   Q = I, R = I:

* "averaged LQR": ``control.lqr`` on the classic averaged model of flight-model §11
  (``flight.averaged_model``), the constant gain applied to the periodic plant;
* "periodic LQR": ``pf.periodic_lqr`` on the LTP plant, a gain K(t) periodic over the wingbeat;
* "lifted LQR": ``control.dlqr`` on the exact once-per-wingbeat model ``pf.lift(sys, 1)``
  (state matrix the monodromy matrix Ψ, input matrix Γ = ∫₀¹ Φ(1, s) B(s) ds), weights
  Q·T, R·T: the state is measured at the start of each wingbeat and the kinematic change
  u_k = −K_d δx(k) held for that wingbeat.

Each is applied to the LTP plant (closed-loop Floquet exponents: ``pf.floquet`` of
``ct.feedback(sys, K)``, the periodic LQR's from its Hamiltonian, the lifted design's from
Ψ − ΓK_d) and simulated after the gust δu(0) = 0.1 U and the pitch disturbance δθ(0) = 0.2 rad
of flight-model §12, on the LTP model (exact responses) and on the nonlinear model
(``flight.nonlinear_system`` + ``ct.feedback`` + ``ct.input_output_response``; the lifted
design wingbeat by wingbeat). It prints the exponents and a cost table (J over the horizon,
peak deviations, peak input and effort ∫δpᵀRδp dt, and the gap between the LTP and the
nonlinear runs), and saves three figures and the table.

What the model is valid for: the inputs are deviations of kinematic parameters, which the
model applies as a change of the parameter in the formulas of the wing motion at the current
time: the wing's own rates do not see δp changing (B(t) is the sensitivity to a constant
change). That is right for changes slow on the wingbeat scale, and for the lifted design's
once-per-wingbeat steps only in that sense (a real wing cannot jump its angle of attack
mid-stroke). The periodic gain asks the kinematics to vary *within* each wingbeat as the
insect would have to realise it: a fast actuator. The LTP model is the linearisation; the
nonlinear runs show how far it carries (the LTP–nonlinear gap column).

Run:  python examples/hover_control.py [--out DIR] [--horizon WINGBEATS]
      (the hover is cached in DIR; a first run searches it, about two minutes)
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import control as ct  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import periodic_flight as pf  # noqa: E402

Q = np.eye(4)
R = np.eye(4)
#: The disturbances of flight-model §12 used here: (c) gust, (d) pitch.
CASES = {"gust δu(0) = 0.1": np.array([0.1, 0.0, 0.0, 0.0]),
         "pitch δθ(0) = 0.2": np.array([0.0, 0.0, 0.0, 0.2])}
#: solve_ivp settings of the nonlinear runs.
#: (1e-7: a hundred thousand times below the LTP-nonlinear gaps it shows)
NONLINEAR = {"solve_ivp_method": "LSODA", "solve_ivp_kwargs": {"rtol": 1e-7, "atol": 1e-10}}
SAMPLES = 40  # output samples per wingbeat


@dataclasses.dataclass(frozen=True)
class Design:
    """A state-feedback design: continuous δp = −K(t) δx, or held once per period."""

    name: str
    gain: object            # K(t) -> (m, n) or (nt, m, n); a sampled design: K_d constant
    sampled: bool           # True: δp = −K_d δx(kT) held on [kT, (k+1)T)
    exponents: np.ndarray   # closed-loop Floquet exponents on the LTP plant
    predicted: np.ndarray | None = None  # what the design model predicts (averaged design)
    loop: object = None     # a continuous design's closed loop on the LTP plant (LTPSystem)


def _progress(msg, t0=[time.perf_counter()]):  # noqa: B006 (one clock for the run)
    print(f"[{time.perf_counter() - t0[0]:6.1f} s] {msg}", flush=True)


# ---- the hover -------------------------------------------------------------------------
def hover(model, cache: Path):
    """The nearest hover of the model, searched once and cached (its kinematics) in ``cache``.

    With the cache the trim is a Newton solve from the cached state with the cached stroke
    amplitude held: the same hover, re-converged (seconds instead of minutes).
    """
    from periodic_flight.flight import NearestChange, nearest_hover, trim

    if cache.exists():
        data = json.loads(cache.read_text())
        tr = trim(model, fixed={"stroke_amplitude": data["stroke_amplitude"]}, x0=data["x0"],
                  params={k: data["params"][k] for k in ("alpha_d", "alpha_u", "phi_bar")})
        return dataclasses.replace(tr, nearest=NearestChange(**data["nearest"]))
    _progress("searching the nearest hover (about two minutes; cached afterwards)")
    tr = nearest_hover(model)
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps({"stroke_amplitude": tr.params["stroke_amplitude"],
                                 "x0": tr.x0.tolist(), "params": dict(tr.params),
                                 "nearest": dataclasses.asdict(tr.nearest)}, indent=1))
    return tr


# ---- the designs -----------------------------------------------------------------------
def constant_gain(K):
    """K(t) of a constant gain, vectorised as the periodic gains are."""
    K = np.asarray(K, dtype=float)
    return lambda t: np.broadcast_to(K, np.shape(t) + K.shape)


def lifted_lqr(sys, Q, R):
    """Once-per-period LQR on the exact lifted model: K_d and the closed-loop exponents.

    ``ξ_{k+1} = Ψ ξ_k + Γ u_k`` (:func:`periodic_flight.lift`, one sample per period),
    ``control.dlqr`` with weights Q·T, R·T; exponents ``ln ν / T``, ν the eigenvalues of
    Ψ − Γ K_d (the closed loop's monodromy matrix: exact for the held input).
    """
    T = sys.period
    lifted = pf.lift(sys, 1)
    K, _, _ = ct.dlqr(lifted.A, lifted.B, Q * T, R * T)
    nu = np.linalg.eigvals(lifted.A - lifted.B @ K)
    return K, np.log(nu.astype(complex)) / T, lifted


# ---- simulations -----------------------------------------------------------------------
def simulate_ltp(sys, design, t, x0):
    """δx (n, nt) and δp (m, nt) of the LTP plant under ``design`` (exact responses)."""
    if design is None:
        return pf.initial_response(sys, t, x0).states, np.zeros((sys.ninputs, t.size))
    if not design.sampled:
        x = pf.initial_response(design.loop, t, x0).states
        return x, -np.einsum("kij,jk->ik", design.gain(t), x)
    return _held(lambda tk, u, xk: pf.forced_response(sys, tk, u, xk).states,
                 design.gain, sys.period, t, x0)


def simulate_nonlinear(nl, design, t, x0):
    """The same on the nonlinear model: ``ct.feedback(nl, K)``, ``ct.input_output_response``."""
    if design is None:
        x = ct.input_output_response(nl, t, 0, x0, **NONLINEAR).states
        return x, np.zeros((nl.ninputs, t.size))
    if not design.sampled:
        K = design.gain if isinstance(design.gain, pf.PeriodicMatrix) else design.gain(0.0)
        x = ct.input_output_response(ct.feedback(nl, K), t, 0, x0, **NONLINEAR).states
        return x, -np.einsum("kij,jk->ik", design.gain(t), x)
    return _held(lambda tk, u, xk: ct.input_output_response(nl, tk, u, xk, **NONLINEAR).states,
                 design.gain, 1.0, t, x0)


def _held(run, K, T, t, x0):
    """Sampled-data loop: δp = −K δx(kT) held over each period, ``run(tk, U, xk)`` per period.

    ``t`` must contain the multiples of T it spans.
    """
    x = np.zeros((len(x0), t.size))
    u = np.zeros((K.shape[0], t.size))
    xk = np.asarray(x0, dtype=float)
    x[:, 0] = xk
    ends = np.flatnonzero(np.isclose(np.mod(t + 0.5 * T, T), 0.5 * T, atol=1e-9))
    for a, b in zip(ends[:-1], ends[1:]):
        uk = -K @ xk
        seg = run(t[a:b + 1], np.repeat(uk[:, None], b + 1 - a, axis=1), xk)
        x[:, a:b + 1] = seg
        u[:, a:b] = uk[:, None]
        xk = seg[:, -1]
    u[:, -1] = u[:, -2]
    return x, u


def cost_row(t, x, u, Q=Q, R=R):
    """J = ∫ (xᵀQx + uᵀRu) dt (trapezoid), peaks and effort of one run."""
    def integral(v):
        return float(np.sum(np.diff(t) * (v[1:] + v[:-1]) / 2))

    effort = integral(np.einsum("ik,ij,jk->k", u, R, u))
    return {"J": integral(np.einsum("ik,ij,jk->k", x, Q, x)) + effort,
            "max|du|": float(np.abs(x[0]).max()), "max|dw|": float(np.abs(x[1]).max()),
            "max|dtheta| (deg)": float(np.degrees(np.abs(x[3]).max())),
            "max|dp| (deg)": float(np.degrees(np.abs(u).max())), "effort": effort}


# ---- the run ---------------------------------------------------------------------------
def main(out: Path, horizon: int = 6):
    from periodic_flight.aero import QuasiSteady
    from periodic_flight.flight import (
        FlightModel,
        averaged_model,
        linearize,
        load_insect,
        nonlinear_system,
    )

    model = FlightModel(load_insect("hawkmoth"), QuasiSteady())
    tr = hover(model, out / "hawkmoth_hover.json")
    _progress(f"hover: {tr.describe()}")
    sys = linearize(model, tr, jit=True)  # A(t), B(t) compiled: many evaluations follow
    avg = averaged_model(model, tr)
    rho_open = pf.floquet(sys).exponents
    _progress(f"open-loop Floquet exponents {np.round(rho_open, 4)}; averaged-model "
              f"eigenvalues {np.round(np.linalg.eigvals(avg.A), 4)}")
    # ---- designs ----------------------------------------------------------------------
    K_avg, _, E_avg = ct.lqr(avg, Q, R)
    loop_avg = ct.feedback(sys, K_avg)  # an LTPSystem: A(t) - B(t) K_avg
    rho_avg = pf.floquet(loop_avg).exponents
    _progress("averaged LQR designed")
    res = pf.periodic_lqr(sys, Q, R)
    _progress(f"periodic LQR designed (dense accuracy {res.dense_error:.1e})")
    K_d, rho_lift, _ = lifted_lqr(sys, Q, R)
    _progress("lifted LQR designed")
    designs = [Design("averaged LQR", constant_gain(K_avg), False, rho_avg, E_avg, loop_avg),
               Design("periodic LQR", res.gain, False, res.exponents, None, res.closed_loop),
               Design("lifted LQR", K_d, True, rho_lift)]
    print("\nclosed-loop Floquet exponents on the LTP plant (per wingbeat):")
    print(f"  {'open loop':<14} {np.round(np.sort_complex(rho_open), 4)}")
    for d in designs:
        print(f"  {d.name:<14} {np.round(np.sort_complex(d.exponents), 4)}")
    print(f"  (averaged LQR as predicted on the averaged model: "
          f"{np.round(np.sort_complex(E_avg), 4)})")
    # ---- disturbances, LTP and nonlinear ------------------------------------------------
    nl = nonlinear_system(model, tr, jit=True)
    t = np.linspace(0.0, horizon, SAMPLES * horizon + 1)
    runs, rows = {}, []
    for case, x0 in CASES.items():
        for d in [None, *designs]:
            name = "open loop" if d is None else d.name
            x_l, u_l = simulate_ltp(sys, d, t, x0)
            try:
                x_n, u_n = simulate_nonlinear(nl, d, t, x0)
            except Exception as exc:  # a diverging open-loop run is a result too
                print(f"  nonlinear {name}, {case}: failed ({exc})")
                x_n = u_n = None
            runs[case, name] = (x_l, u_l, x_n, u_n)
            for model_name, x, u in (("LTP", x_l, u_l), ("nonlinear", x_n, u_n)):
                if x is None:
                    continue
                row = {"case": case, "design": name, "model": model_name, **cost_row(t, x, u)}
                if model_name == "nonlinear":
                    row["LTP-nonlinear gap"] = float(np.abs(x_l - x).max() / np.abs(x).max())
                rows.append(row)
            _progress(f"{case}: {name} simulated")
    _print_table(rows, horizon)
    for case, x0 in CASES.items():
        print(f"  periodic LQR, {case}: x0ᵀP(0)x0 = {res.cost(x0):.4g} (the optimum over an "
              "infinite horizon on the LTP plant)")
    # ---- outputs ----------------------------------------------------------------------
    out.mkdir(parents=True, exist_ok=True)
    (out / "hover_control.json").write_text(json.dumps({
        "hover": tr.describe(), "horizon_wingbeats": horizon,
        "exponents": {"open loop": _c(rho_open), **{d.name: _c(d.exponents) for d in designs},
                      "averaged LQR, predicted": _c(E_avg)},
        "table": rows}, indent=1))
    figs = [_exponent_figure(rho_open, designs), _response_figure(t, runs, sys.input_labels),
            _gain_figure(sys, res, K_avg, K_d)]
    for fig, stem in zip(figs, ("exponents", "responses", "gains")):
        path = out / f"hover_control_{stem}.png"
        fig.savefig(path, dpi=130)
        _progress(f"saved {path}")
    _progress(f"done; CPU {time.process_time():.0f} s")
    return rows


def _c(values):
    return [[float(v.real), float(v.imag)] for v in np.sort_complex(np.asarray(values))]


def _print_table(rows, horizon):
    keys = ["J", "max|du|", "max|dw|", "max|dtheta| (deg)", "max|dp| (deg)", "effort",
            "LTP-nonlinear gap"]
    print(f"\ncost over {horizon} wingbeats, J = ∫(δxᵀQδx + δpᵀRδp)dt, Q = R = I "
          "(units of flight-model §5, δp in rad):")
    head = f"  {'case':<18}{'design':<14}{'model':<10}" + "".join(f"{k:>19}" for k in keys)
    print(head)
    for r in rows:
        vals = "".join(f"{r[k]:>19.4g}" if k in r else f"{'':>19}" for k in keys)
        print(f"  {r['case']:<18}{r['design']:<14}{r['model']:<10}{vals}")


def _exponent_figure(rho_open, designs):
    fig, ax = plt.subplots(figsize=(6.4, 4.6), layout="constrained")
    ax.plot(rho_open.real, rho_open.imag, "kx", ms=9, mew=1.6, label="open loop")
    for k, d in enumerate(designs):
        ax.plot(d.exponents.real, d.exponents.imag, "o", color=f"C{k}", ms=7,
                label=f"{d.name} on the LTP plant")
        if d.predicted is not None:
            ax.plot(d.predicted.real, d.predicted.imag, "o", mfc="none", color=f"C{k}",
                    ms=11, label=f"{d.name} as predicted (averaged model)")
    ax.axvline(0, color="0.7", lw=0.8)
    ax.axhline(0, color="0.85", lw=0.6)
    ax.set_xlabel("Re ρ (per wingbeat)")
    ax.set_ylabel("Im ρ (per wingbeat)")
    ax.set_title("hawkmoth hover: closed-loop Floquet exponents")
    ax.legend(fontsize="small")
    return fig


def _response_figure(t, runs, inputs):
    cases = list(CASES)
    names = ["open loop", "averaged LQR", "periodic LQR", "lifted LQR"]
    fig, axes = plt.subplots(len(cases), 3, figsize=(12, 6.5), sharex=True,
                             layout="constrained")
    for i, case in enumerate(cases):
        for k, name in enumerate(names):
            x_l, u_l, x_n, u_n = runs[case, name]
            color = "0.5" if name == "open loop" else f"C{k - 1}"
            rows = ((x_l[0], "δu / U"), (np.degrees(x_l[3]), "δθ (deg)"))
            for j, (vals, lab) in enumerate(rows):
                axes[i, j].plot(t, vals, "--", color=color, lw=1)
                if x_n is not None:
                    nl_vals = x_n[0] if j == 0 else np.degrees(x_n[3])
                    axes[i, j].plot(t, nl_vals, "-", color=color, lw=1.4,
                                    label=name if i == 0 and j == 0 else None)
                axes[i, j].set_ylabel(lab)
            if name != "open loop":
                big = np.argmax(np.abs(u_l).max(axis=1))
                axes[i, 2].plot(t, np.degrees(u_l[big]), "--", color=color, lw=1)
                if u_n is not None:
                    axes[i, 2].plot(t, np.degrees(u_n[big]), "-", color=color, lw=1.4,
                                    label=f"{name}: {inputs[big]}")
        axes[i, 2].set_ylabel("largest input (deg)")
        axes[i, 2].legend(fontsize="small")
        axes[i, 0].set_title(case, loc="left", fontsize="medium")
    for ax in axes[-1]:
        ax.set_xlabel("t / T (wingbeats)")
    axes[0, 0].legend(fontsize="small", title="solid: nonlinear, dashed: LTP",
                      title_fontsize="small")
    return fig


def _gain_figure(sys, res, K_avg, K_d):
    tp = np.linspace(0.0, 1.0, 201)
    Kt = res.K(tp)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharex=True, layout="constrained")
    for ax, j, state in ((axes[0], 2, "q"), (axes[1], 3, "θ")):
        for i, inp in enumerate(sys.input_labels):
            ax.plot(tp, Kt[:, i, j], color=f"C{i}", label=f"{inp}: periodic K(t)")
            ax.axhline(K_avg[i, j], color=f"C{i}", ls="--", lw=1)
            ax.axhline(K_d[i, j], color=f"C{i}", ls=":", lw=1.2)
        ax.set_title(f"gains on δ{state} (dashed: averaged LQR, dotted: lifted LQR)",
                     fontsize="medium")
        ax.set_xlabel("t / T")
    axes[0].set_ylabel("gain (rad per unit of §5)")
    axes[0].legend(fontsize="small")
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"))
    parser.add_argument("--horizon", type=int, default=6, help="wingbeats simulated")
    args = parser.parse_args()
    main(args.out, args.horizon)
