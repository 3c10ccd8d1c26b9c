r"""LQR on the averaged model vs periodic LQR on the LTP plant of an unstable oscillator.

The plant is a parametrically pumped oscillator inside its instability tongue, with an
actuator whose effectiveness varies over the cycle,

    q'' − 0.05 q' + (1 + 2.5 cos ω_p t) q = (1 + 0.8 sin ω_p t) F,    ω_p = 2.2,

and the cost is J = ∫ (q² + 0.1 v² + F²) dt. Two designs:

* "averaged": control.lqr on the averaged LTI model (pf.average), the constant gain then
  applied to the periodic plant (control.feedback(sys, K): the closed loop is an LTPSystem);
* "periodic": pf.periodic_lqr on the LTP plant, the T-periodic gain K(t).

The script prints the closed-loop Floquet exponents and the cost from x0 = (1, 0) of each
(the periodic design's cost is x0ᵀP(0)x0, checked against the simulated integral), and
saves a figure with the two simulations and the periodic gain.

Run:  python examples/periodic_lqr.py [--out DIR]      (saves periodic_lqr.png)
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import control  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import periodic_flight as pf  # noqa: E402
from periodic_flight.ltp import periodic_lqr  # noqa: E402

WP = 2.2
Q = np.diag([1.0, 0.1])
R = np.array([[1.0]])


def plant(pump=2.5):
    A = lambda t: np.array([[0.0, 1.0], [-(1.0 + pump * np.cos(WP * t)), 0.05]])  # noqa: E731
    B = lambda t: np.array([[0.0], [1.0 + 0.8 * np.sin(WP * t)]])  # noqa: E731
    return pf.ltp(A, B, period=2 * np.pi / WP, states=["q", "v"], inputs="F", name="pumped")


def simulate(closed, gain, t, x0):
    """Free response of a closed loop, its control F = −K(t)x and the running cost."""
    x = pf.initial_response(closed, t, x0).states
    u = -np.einsum("kij,jk->ik", gain(t), x)
    running = np.einsum("ik,ij,jk->k", x, Q, x) + np.einsum("ik,ij,jk->k", u, R, u)
    cost = np.concatenate([[0.0], np.cumsum(np.diff(t) * (running[1:] + running[:-1]) / 2)])
    return x, u, cost


def main(out: Path):
    sys = plant()
    T = sys.period
    print("open-loop Floquet exponents:", np.round(sys.poles(), 4))
    # ---- design 1: LQR on the averaged model ----------------------------------------------
    K_avg, _, E_avg = control.lqr(pf.average(sys), Q, R)
    closed_avg = control.feedback(sys, K_avg)  # an LTPSystem again: A(t) - B(t) K_avg
    rho_avg = closed_avg.poles()
    # ---- design 2: periodic LQR -----------------------------------------------------------
    res = periodic_lqr(sys, Q, R)
    print(f"averaged-model LQR: exponents predicted on the averaged model "
          f"{np.round(E_avg, 4)}, actual on the LTP plant {np.round(rho_avg, 4)}")
    print(f"periodic LQR:       exponents {np.round(res.exponents, 4)}")
    # ---- simulation -----------------------------------------------------------------------
    x0 = np.array([1.0, 0.0])
    t = np.linspace(0.0, 16 * T, 16 * 100 + 1)
    xa, ua, Ja = simulate(closed_avg, lambda s: np.broadcast_to(K_avg, (s.size, 1, 2)), t, x0)
    xp, up, Jp = simulate(res.closed_loop, res.K, t, x0)
    print(f"cost from x0 = {x0}: averaged design {Ja[-1]:.4f} (simulated over {t[-1]:.0f} s), "
          f"periodic design {Jp[-1]:.4f} simulated, {res.cost(x0):.4f} = x0ᵀP(0)x0")
    # ---- figure ---------------------------------------------------------------------------
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex="col")
    lab_a = f"averaged-model LQR (max Re ρ = {rho_avg.real.max():.3f}, J = {Ja[-1]:.2f})"
    lab_p = f"periodic LQR (max Re ρ = {res.exponents.real.max():.3f}, J = {res.cost(x0):.2f})"
    axes[0, 0].plot(t, xa[0], label=lab_a)
    axes[0, 0].plot(t, xp[0], label=lab_p)
    axes[0, 0].set_ylabel("q")
    axes[0, 0].legend(fontsize=8)
    axes[0, 0].set_title("closed-loop response from x0 = (1, 0)")
    axes[1, 0].plot(t, ua[0])
    axes[1, 0].plot(t, up[0])
    axes[1, 0].set_ylabel("F")
    axes[1, 0].set_xlabel("t [s]")
    tp = np.linspace(0.0, T, 121)
    Kt = res.K(tp)
    for j, name in enumerate(sys.state_labels):
        axes[0, 1].plot(tp / T, Kt[:, 0, j], label=f"K_{name}(t) periodic")
        axes[0, 1].axhline(K_avg[0, j], color=f"C{j}", ls="--", lw=1,
                           label=f"K_{name} averaged design")
    axes[0, 1].legend(fontsize=8)
    axes[0, 1].set_title("gains over one period")
    Pt = res.P(tp)
    for (i, j) in ((0, 0), (0, 1), (1, 1)):
        axes[1, 1].plot(tp / T, Pt[:, i, j], label=f"P[{i},{j}](t)")
    axes[1, 1].legend(fontsize=8)
    axes[1, 1].set_xlabel("t / T")
    axes[1, 1].set_title("periodic Riccati solution")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "periodic_lqr.png"
    fig.savefig(path, dpi=120)
    print(f"saved {path}")
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"))
    main(parser.parse_args().out)
