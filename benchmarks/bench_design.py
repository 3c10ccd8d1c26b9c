"""Controller design on the real plant: periodic LQR/LQG of the hawkmoth hover (issue 13).

The plant is the LTP model of the quasi-steady hawkmoth hover (``flight.linearize`` of
``flight.nearest_hover(model)``): 4 states (u, w, q, θ), A(t) and B(t) CasADi functions
evaluated along the orbit, period one wingbeat. Measured, each against a baseline in the
same run (rows of ``benchmarks/_rows.py``: ratio = value / baseline, below 1 faster than
the baseline; issue 13's absolute goals in ``target``):

1. ``periodic_lqr`` with 1 input (dα_d) and with 4 inputs, including its closed-loop
   exponents (target <= 10 s); baseline: one Floquet analysis of the open-loop plant (the
   least any method evaluating A(t) over a period to 1e-13 costs); ratio = LQR / Floquet.
   The closed-loop exponents (the stable half of the Hamiltonian's) are checked against a
   Floquet analysis of the closed loop.
2. K(t) at 1024 points (target <= 0.1 s); baseline: K by re-integrating the Hamiltonian
   system from the nearest shooting node to each time (how it was evaluated before),
   timed on 8 points and scaled to 1024; ratio = dense / re-integrated; the two agree to the
   dense accuracy.
3. ``periodic_lqg`` with (q, θ) measured, for scale (no baseline, no target).

Wall and CPU (``process_time``) times, and the machine's load (``os.getloadavg``). The trim
itself (about 100 s on a loaded machine) is not timed.
"""

from __future__ import annotations

import os
import time

import numpy as np
from _rows import print_rows, row

import periodic_flight as pf


def _load():
    return "load {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def hawkmoth():
    """The model and its hover (nearest hover: the hawkmoth's data fall short of its weight)."""
    from periodic_flight.aero import QuasiSteady
    from periodic_flight.flight import FlightModel, load_insect, nearest_hover

    model = FlightModel(load_insect("hawkmoth"), QuasiSteady())
    return model, nearest_hover(model)


def _gain_by_reintegration(res, sys, R, t):
    """K(t) the way it used to be evaluated: the Hamiltonian integrated from the next node."""
    import importlib

    col = importlib.import_module("periodic_flight.ltp._collocation")
    ric = importlib.import_module("periodic_flight.ltp._riccati")
    lqr = importlib.import_module("periodic_flight.ltp._periodic_lqr")
    H = lqr.lqr_hamiltonian(sys, lqr.check_weight(np.eye(sys.nstates), 1.0, (4, 4), "Q",
                                                  False),
                            lqr.check_weight(R, 1.0, R.shape, "R", True))
    nodes = res.node_times
    n = sys.nstates
    out = []
    for ti in t:
        k = min(int(np.searchsorted(nodes, ti, side="right")), len(nodes) - 1)
        # stable subspace at the node from P there: span [I; P]
        Z = np.linalg.qr(np.vstack([np.eye(n), res.node_P[k]]))[0]
        edges = col.edges_with(ti, nodes[k], sys.breakpoints, 1.0)
        _, fs = col.transition_leaves(H, edges, tol=1e-13, cond_max=np.inf)
        for F in reversed(fs):
            Z = ric.symplectic_inverse(F) @ Z
        P = ric.graph(Z)
        out.append(np.linalg.solve(R, sys.B(ti).T @ P))
    return np.asarray(out)


def run() -> list[dict]:
    """Time the designs on the hawkmoth plant; return the records."""
    from periodic_flight.flight import linearize

    model, tr = hawkmoth()
    rows = []
    for inputs in (("alpha_d",), ("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u")):
        sys = linearize(model, tr, inputs=inputs)
        m = len(inputs)
        R = np.eye(m)
        t_fl, c_fl, fd = _timed(lambda: pf.floquet(linearize(model, tr, inputs=inputs)))
        t_lqr, c_lqr, res = _timed(lambda: pf.periodic_lqr(sys, np.eye(4), R))  # noqa: B023
        check = pf.floquet(res.closed_loop).exponents
        err = float(np.max(np.abs(np.sort_complex(check) - np.sort_complex(res.exponents))))
        rows.append(row(
            f"periodic_lqr hawkmoth hover, {m} input{'s' if m > 1 else ''}", t_lqr, "s",
            baseline=t_fl, target=10.0, target_note="issue 13: ≤ 10 s",
            note="baseline: a Floquet analysis of the open-loop plant; "
                 f"CPU {c_lqr:.1f} s (Floquet of the plant {c_fl:.1f} s); closed-loop "
                 f"exponents {np.round(res.exponents, 4)} agree with a Floquet analysis of "
                 f"the closed loop to {err:.1e}; dense P, K accuracy {res.dense_error:.1e} "
                 f"on {res.gain.edges.size - 1} pieces; open loop {np.round(fd.exponents, 4)}"
                 f"; {_load()}"))
        t = np.linspace(0.0, 1.0, 1024, endpoint=False)
        t_k, c_k, K = _timed(lambda: res.K(t))  # noqa: B023
        sub = t[::128]
        t_re, c_re, K_re = _timed(lambda: _gain_by_reintegration(res, sys, R, sub))  # noqa: B023
        diff = float(np.max(np.abs(K[::128] - K_re)) / np.max(np.abs(K_re)))
        rows.append(row(
            f"K(t) at 1024 points, hawkmoth, {m} input{'s' if m > 1 else ''}", t_k, "s",
            baseline=t_re * 128, target=0.1, target_note="issue 13: ≤ 0.1 s",
            note=f"baseline: re-integration from the nearest node, {t_re:.2f} s for 8 "
                 f"points, scaled; dense vs re-integrated K: {diff:.1e} (relative); "
                 f"CPU {c_k * 1e3:.1f} ms; {_load()}"))
    sys = linearize(model, tr, inputs=("alpha_d",))
    meas = pf.ltp(sys.A, sys.B, np.array([[0, 0, 1.0, 0], [0, 0, 0, 1.0]]), period=1.0,
                  states=sys.state_labels, inputs=sys.input_labels,
                  outputs=["q", "theta"], breakpoints=sys.breakpoints)
    t_g, c_g, lqg = _timed(lambda: pf.periodic_lqg(meas, np.eye(4), np.eye(1), np.eye(1),
                                                   1e-4 * np.eye(2)))
    rows.append(row(
        "periodic_lqg hawkmoth hover, dα_d from (q, θ)", t_g, "s",
        note=f"CPU {c_g:.1f} s; closed-loop exponents {np.round(lqg.exponents, 3)}; "
             f"{_load()}"))
    return rows


if __name__ == "__main__":
    print_rows(run())
