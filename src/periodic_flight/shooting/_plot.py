"""Figures of periodic orbits and branches (matplotlib), returned as ``control.ControlPlot``."""

from __future__ import annotations

import numpy as np

__all__ = ["branch_plot", "orbit_plot"]


def orbit_plot(orbit, *, fig=None):
    """States over one period (left) and multipliers on the unit circle (right).

    Returns
    -------
    control.ControlPlot
        ``axes`` (1, 2); ``lines[0, 0]`` one line per state (labelled by name),
        ``lines[0, 1]`` the multipliers.
    """
    import control
    import matplotlib.pyplot as plt

    fig = fig or plt.figure(figsize=(10, 4.2))
    ax_x, ax_mu = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1]})
    lines = np.empty((1, 2), dtype=object)
    lines[0, 0] = [ax_x.plot(orbit.timepts, orbit.states[i], label=name)[0]
                   for i, name in enumerate(orbit.names)]
    ax_x.set_xlabel("t")
    ax_x.set_ylabel("state")
    ax_x.set_title(f"periodic orbit, T = {orbit.period:.6g}")
    legend = ax_x.legend(fontsize=8)
    th = np.linspace(0, 2 * np.pi, 361)
    ax_mu.plot(np.cos(th), np.sin(th), color="0.6", lw=0.8)
    nu = orbit.multipliers
    lines[0, 1] = ax_mu.plot(nu.real, nu.imag, "x", ms=9, mew=2, label="multipliers")
    ax_mu.set_aspect("equal")
    ax_mu.set_xlabel("Re ν")
    ax_mu.set_ylabel("Im ν")
    ax_mu.set_title("Floquet multipliers")
    fig.tight_layout()
    return control.ControlPlot(lines, np.array([[ax_x, ax_mu]]), fig, legend)


def branch_plot(branch, *, state=0, fig=None):
    """Amplitude (max − min over the period) of one state, and the largest |ν|, along a branch.

    Returns
    -------
    control.ControlPlot
        ``axes`` (1, 2); ``lines[0, 0]`` the amplitude, ``lines[0, 1]`` the largest |ν|.
    """
    import control
    import matplotlib.pyplot as plt

    fig = fig or plt.figure(figsize=(9, 4.2))
    ax_a, ax_mu = fig.subplots(1, 2)
    names = branch.orbits[0].names if branch.orbits else [str(state)]
    i = names.index(state) if isinstance(state, str) else int(state)
    amp = np.array([0.5 * np.ptp(o.states[i]) for o in branch.orbits])
    mu = np.array([np.max(np.abs(o.multipliers)) for o in branch.orbits])
    v = np.asarray(branch.values[: len(branch.orbits)])
    lines = np.empty((1, 2), dtype=object)
    lines[0, 0] = ax_a.plot(v, amp, ".-", label="amplitude")
    lines[0, 1] = ax_mu.plot(v, mu, ".-", label="max |ν|")
    ax_mu.axhline(1.0, color="0.6", lw=0.8)
    ax_a.set_xlabel(branch.param)
    ax_a.set_ylabel(f"amplitude of {names[i]}")
    ax_mu.set_xlabel(branch.param)
    ax_mu.set_ylabel("max |ν|")
    ax_a.set_title("branch of periodic orbits")
    ax_mu.set_title("largest multiplier")
    fig.tight_layout()
    return control.ControlPlot(lines, np.array([[ax_a, ax_mu]]), fig)
