"""Map figures of a sweep: the averaging error over the swept axes and the non-dimensional ones.

``growth_ratio`` (the averaged model's oscillatory growth rate over the Floquet one, 1 where the
averaged model is right) is drawn over the swept fields (a line for a 1D sweep, filled contours
for a 2D one; nearest hovers ringed, failed points crossed) and over the axes of the paper's
hypothesis: the wing-to-body mass ratio 2 m_w / m_b and the frequency ratio (wingbeats per
period of the averaged oscillatory mode). The built-in insects are marked where their data
fall inside the plotted range (their wing-mass ratio as a line on the non-dimensional map).
"""

from __future__ import annotations

import numpy as np

__all__ = ["sweep_plot"]


def _builtin_ratios() -> dict:
    from ._insect import builtin_insects, load_insect

    out = {}
    for name in builtin_insects():
        ins = load_insect(name)
        out[name] = 2.0 * ins.wing.mass / ins.body.mass
    return out


def _label(ax) -> str:
    return f"{ax.path} ({ax.unit})" if ax.unit != "1" else ax.path


def _mark_points(axp, res, xs, ys):
    hover = np.array([r.get("hover") for r in res.records]).reshape(res.shape)
    status = np.array([r["status"] for r in res.records]).reshape(res.shape)
    near = hover == "nearest"
    bad = status != "ok"
    if near.any():
        axp.plot(xs[near], ys[near], "o", mfc="none", mec="k", ms=7,
                 label="nearest hover (Φ changed)")
    if bad.any():
        axp.plot(xs[bad], ys[bad], "x", color="r", ms=7, label="failed")


def sweep_plot(res, *, column: str = "growth_ratio") -> dict:
    """Figures of a :class:`SweepResult`: ``{"map_axes": ..., "map_nondimensional": ...}``.

    Returns
    -------
    dict of control.ControlPlot
    """
    import control
    import matplotlib.pyplot as plt

    z = res.values(column)
    figs = {}
    fig, axp = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
    if len(res.axes) == 1:
        a = res.axes[0]
        x = a.display
        lines = axp.plot(x, z, "o-", label=column)
        _mark_points(axp, res, x, z)
        axp.axhline(1.0, color="0.5", lw=0.8)
        axp.set_xlabel(_label(a))
        axp.set_ylabel(column)
        if a.log:
            axp.set_xscale("log")
        own = res.insect
        section, name = a.path.split(".", 1)
        nominal = getattr(getattr(own, section), name)
        nominal = np.degrees(nominal) if a.unit == "deg" else nominal
        if x.min() <= nominal <= x.max():
            axp.axvline(nominal, color="C3", ls="--", lw=1, label=own.name)
    else:
        a, b = res.axes
        X, Y = np.meshgrid(a.display, b.display, indexing="ij")
        finite = np.isfinite(z)
        if finite.sum() >= 4 and min(res.shape) >= 2:
            cs = axp.contourf(X, Y, np.ma.masked_invalid(z), levels=12, cmap="viridis")
            fig.colorbar(cs, ax=axp, label=column)
            axp.contour(X, Y, np.ma.masked_invalid(z), levels=[1.1, 1.25], colors="w",
                        linewidths=1)
        lines = axp.plot(X.ravel(), Y.ravel(), ".", color="k", ms=3)
        _mark_points(axp, res, X, Y)
        axp.set_xlabel(_label(a))
        axp.set_ylabel(_label(b))
        if a.log:
            axp.set_xscale("log")
        if b.log:
            axp.set_yscale("log")
        axp.plot([_nominal(res, a)], [_nominal(res, b)], "*", color="C3", ms=12,
                 label=res.insect.name)
    axp.set_title(f"{res.insect.name}: {column} (averaged / Floquet growth rate)",
                  fontsize="medium")
    axp.legend(fontsize="small")
    figs["map_axes"] = control.ControlPlot(np.array([[lines]], dtype=object),
                                           np.array([[axp]]), fig)

    fig2, ax2 = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
    x, y = res.values("wing_mass_ratio").ravel(), res.values("frequency_ratio").ravel()
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(z.ravel())
    sc = ax2.scatter(x[ok], y[ok], c=z.ravel()[ok], cmap="viridis", s=30)
    if ok.any():
        fig2.colorbar(sc, ax=ax2, label=column)
    lo, hi = (x[ok].min(), x[ok].max()) if ok.any() else (0, 1)
    for name, ratio in _builtin_ratios().items():
        if lo <= ratio <= hi and "beta" not in name:
            ax2.axvline(ratio, color="0.4", ls=":", lw=1)
            ax2.text(ratio, ax2.get_ylim()[1], f" {name}", rotation=90, va="top",
                     fontsize="small")
    ax2.set_xlabel("wing-to-body mass ratio 2 m_w / m_b")
    ax2.set_ylabel("frequency ratio: wingbeats per oscillatory period (averaged)")
    ax2.set_title(f"{res.insect.name}: {column} over the non-dimensional axes",
                  fontsize="medium")
    figs["map_nondimensional"] = control.ControlPlot(np.array([[sc]], dtype=object),
                                                     np.array([[ax2]]), fig2)
    return figs


def _nominal(res, a) -> float:
    section, name = a.path.split(".", 1)
    v = getattr(getattr(res.insect, section), name)
    return float(np.degrees(v)) if a.unit == "deg" else float(v)
