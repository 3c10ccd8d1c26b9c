r"""Validation cases of the solver against published values (aerodynamics §2).

* ``cylinder-re40`` (steady): C_D in 1.50–1.62, recirculation length L/D in 2.1–2.35;
* ``cylinder-re100`` (shedding): St in 0.160–0.168, mean C_D in 1.30–1.40, lift amplitude C_L′
  in 0.30–0.36;
* ``ellipse-translation``: C_L, C_D averaged over chords 2–5 of travel at α = 15°…75°, within
  25 % of 1.2 sin 2α and 1.4 − cos 2α (Wang, Birch & Dickinson 2004), at Re 100, the middle of
  the range Re ≈ 75–115 of the computations that fit was made from (the reference accepts
  Re 75–1000, but the fit's drag at small α, 1.4 − cos 2α → 0.4, is a skin friction, which
  falls as Re^−1/2: at Re 200 the same section has 30 % less drag at 15°);
* ``convergence``: cycle-mean forces of a hovering stroke change < 2 % from the default to a
  finer grid and step.

Each case runs on the default grids (:func:`circle_grid`, :func:`ellipse_grid`), prints a
table (ours, reference, pass), and optionally writes a JSON file and a PNG figure.
"""

from __future__ import annotations

import json as _json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ._analysis import recirculation_length, shedding_statistics, window_mean
from ._forces import surface_loads
from ._grid import EllipticGrid, circle_grid, ellipse_grid
from ._motion import RigidMotion, hovering, translation
from ._simulate import FlowResult, SolverOptions, simulate

__all__ = ["CASES", "ValidationResult", "validate"]

#: Names accepted by :func:`validate` (besides ``'all'``).
CASES = ("cylinder-re40", "cylinder-re100", "ellipse-translation", "convergence")


@dataclass(frozen=True)
class Check:
    """One validated quantity: our value against an accepted range."""

    quantity: str
    value: float
    low: float
    high: float
    reference: str
    reason: str = ""

    @property
    def passed(self) -> bool:
        """Whether ``low <= value <= high``."""
        return bool(self.low <= self.value <= self.high)


@dataclass(frozen=True)
class ValidationResult:
    """Outcome of one validation case.

    Attributes
    ----------
    case : str
        Case name.
    checks : tuple of Check
        Quantities with their accepted ranges.
    values : dict
        Measured numbers (the JSON content).
    elapsed : float
        Wall time in seconds.
    figure : str or None
        Path of the written figure.
    """

    case: str
    checks: tuple
    values: dict = field(repr=False)
    elapsed: float
    figure: str | None = None

    @property
    def passed(self) -> bool:
        """Whether every check passed."""
        return all(c.passed for c in self.checks)

    def table(self) -> str:
        """Return the result as a plain-text table (quantity, ours, reference, pass)."""
        rows = [("quantity", "ours", "reference", "pass")]
        for c in self.checks:
            rows.append((c.quantity, f"{c.value:.4g}", c.reference, "yes" if c.passed else "FAIL"))
        w = [max(len(r[i]) for r in rows) for i in range(4)]
        lines = [f"{self.case}  ({self.elapsed:.0f} s)"]
        for k, r in enumerate(rows):
            lines.append("  ".join(s.ljust(w[i]) for i, s in enumerate(r)).rstrip())
            if k == 0:
                lines.append("  ".join("-" * x for x in w))
        for c in self.checks:
            if not c.passed and c.reason:
                lines.append(f"  {c.quantity} FAIL: {c.reason}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (
            f"ValidationResult({self.case!r}, passed={self.passed}, "
            f"{len(self.checks)} checks, {self.elapsed:.0f} s)"
        )


# -- cases ------------------------------------------------------------------------------------
def _range(value, low, high, name, ref=None):
    return Check(name, float(value), low, high, ref or f"{low:g}-{high:g}")


def cylinder_re40(grid: EllipticGrid | None = None, t_end: float = 70.0) -> tuple:
    """Steady flow past a circular cylinder at Re = 40 (impulsive start, run to steady state)."""
    grid = circle_grid() if grid is None else grid
    res = simulate(
        grid, translation(speed=1.0), 1.0 / 40.0, t_end, options=SolverOptions(record_every=10)
    )
    c = res.coefficients(1.0, 1.0)
    cd = window_mean(c["t"], c["cx"], t_end - 5.0, t_end)
    length = recirculation_length(grid, res.final)
    values = {"cd": cd, "recirculation_length": length, "reynolds": 40.0}
    checks = (
        _range(cd, 1.50, 1.62, "C_D"),
        _range(length, 2.1, 2.35, "L/D"),
    )
    return values, checks, res


def _shedding_motion(speed: float = 1.0) -> RigidMotion:
    # a transverse displacement pulse of half a diameter at t = 4 breaks the symmetry
    return RigidMotion(
        position=lambda t: complex(-speed * t, 0.5 * math.exp(-((t - 4.0) ** 2))),
        angle=lambda t: 0.0,
    )


def cylinder_re100(grid: EllipticGrid | None = None, t_end: float = 150.0) -> tuple:
    """Periodic vortex shedding behind a circular cylinder at Re = 100."""
    grid = circle_grid() if grid is None else grid
    res = simulate(
        grid, _shedding_motion(), 1.0 / 100.0, t_end, options=SolverOptions(record_every=5)
    )
    c = res.coefficients(1.0, 1.0)
    stats = shedding_statistics(c["t"], c["cx"], c["cy"], periods=3)
    values = dict(stats, reynolds=100.0)
    checks = (
        _range(stats["strouhal"], 0.160, 0.168, "St"),
        _range(stats["cd_mean"], 1.30, 1.40, "mean C_D"),
        _range(stats["cl_amplitude"], 0.30, 0.36, "C_L'"),
    )
    return values, checks, res


def ellipse_translation(
    grid: EllipticGrid | None = None,
    alphas_deg: tuple = (15.0, 30.0, 45.0, 60.0, 75.0),
    reynolds: float = 100.0,
    travel: tuple = (2.0, 5.0),
) -> tuple:
    """Thin ellipse started impulsively at angle of attack α; C_L, C_D over chords 2–5.

    The Reynolds number is 100, the middle of Re ≈ 75–115 of the 2D computations behind the
    fit C_L = 1.2 sin 2α, C_D = 1.4 − cos 2α (Wang, Birch & Dickinson 2004): at small α the
    drag is mostly skin friction, ∝ Re^−1/2, so the fit holds only near the Reynolds number it
    was made at. The values also hold the pressure and shear parts of C_L and C_D, and a failed
    check says which part is off.
    """
    grid = ellipse_grid() if grid is None else grid
    nu = 1.0 / reynolds
    cls, cds, parts, results = [], [], [], []
    for a in alphas_deg:
        al = math.radians(a)
        samples: list = []

        def split(s, samples=samples):
            if s.steps % 5 == 0 or s.t >= travel[1] - 1e-12:  # as simulate records
                loads = surface_loads(grid, s.omega, s.frame, nu)
                rot = complex(math.cos(s.frame.angle), math.sin(s.frame.angle))
                samples.append((s.t, loads.pressure_force * rot, loads.viscous_force * rot))

        res = simulate(
            grid,
            translation(speed=1.0, alpha=al),
            nu,
            travel[1],
            options=SolverOptions(record_every=5),
            callback=split,
        )
        q = 0.5 * grid.chord
        c = res.coefficients(1.0, grid.chord)
        cls.append(window_mean(c["t"], c["cy"], *travel))
        cds.append(window_mean(c["t"], c["cx"], *travel))
        ts = np.array([x[0] for x in samples])
        fp = np.array([x[1] for x in samples]) / q
        fv = np.array([x[2] for x in samples]) / q
        parts.append(
            {
                "cd_pressure": window_mean(ts, fp.real, *travel),
                "cd_shear": window_mean(ts, fv.real, *travel),
                "cl_pressure": window_mean(ts, fp.imag, *travel),
                "cl_shear": window_mean(ts, fv.imag, *travel),
            }
        )
        results.append(res)
    checks = []
    for a, cl, cd, part in zip(alphas_deg, cls, cds, parts):
        fl, fd = 1.2 * math.sin(math.radians(2 * a)), 1.4 - math.cos(math.radians(2 * a))
        for name, ours, fit, key in (("C_L", cl, fl, "cl"), ("C_D", cd, fd, "cd")):
            reason = (
                f"{100 * (ours / fit - 1):+.0f} % of the fit; pressure part "
                f"{part[key + '_pressure']:.3f}, shear part {part[key + '_shear']:.3f} "
                f"at Re {reynolds:g} (grid and step convergence: docs/cfd.rst)"
            )
            checks.append(
                Check(
                    f"{name} {a:g} deg",
                    float(ours),
                    0.75 * fit,
                    1.25 * fit,
                    f"{fit:.3f} +-25%",
                    reason,
                )
            )
    values = {
        "alpha_deg": list(alphas_deg),
        "cl": cls,
        "cd": cds,
        "cl_fit": [1.2 * math.sin(math.radians(2 * a)) for a in alphas_deg],
        "cd_fit": [1.4 - math.cos(math.radians(2 * a)) for a in alphas_deg],
        **{
            k: [p[k] for p in parts]
            for k in ("cd_pressure", "cd_shear", "cl_pressure", "cl_shear")
        },
        "reynolds": reynolds,
        "thickness": grid.thickness_ratio,
    }
    return values, tuple(checks), results


def hover_cycle_means(res: FlowResult, motion: RigidMotion, period: float, cycle: int) -> dict:
    """Cycle-mean vertical force and stroke-opposing drag coefficients of a hovering run.

    C̄_V = ⟨F_y⟩ / (½ U² c) and C̄_D = ⟨−F_x sign(ẋ)⟩ / (½ U² c) over cycle ``cycle`` (0-based),
    U = 1 the peak stroke speed.
    """
    c = res.coefficients(1.0, res.grid.chord)
    t0, t1 = cycle * period, (cycle + 1) * period
    h = 1e-5
    xdot = np.array(
        [(motion.position(t + h) - motion.position(t - h)).real / (2 * h) for t in c["t"]]
    )
    return {
        "cv_mean": window_mean(c["t"], c["cy"], t0, t1),
        "cd_mean": window_mean(c["t"], -c["cx"] * np.sign(xdot), t0, t1),
    }


def convergence(
    grid: EllipticGrid | None = None,
    cycles: int = 2,
    reynolds: float = 150.0,
    refine: float = 1.2,
    cfl_factor: float = 0.8,
) -> tuple:
    """Cycle-mean forces of a hovering stroke at the default and at a finer grid and step.

    The finer run has ``refine`` times the nodes in μ and θ, and a step smaller by
    ``cfl_factor`` (CFL limit) and by refine² (the viscous limit scales with Δμ²).
    """
    grid = ellipse_grid() if grid is None else grid
    fine = replace(
        grid,
        n_mu=int(round(grid.n_mu * refine)),
        n_theta=2 * int(round(grid.n_theta * refine / 2)),
    )
    motion = hovering()
    amp = 2.5
    period = math.pi * amp  # f = 1/(pi A): peak speed 1
    opts = SolverOptions(record_every=5)
    out, results = {}, []
    for name, g, o in (
        ("default", grid, opts),
        (
            "fine",
            fine,
            replace(opts, cfl=opts.cfl * cfl_factor),
        ),
    ):
        res = simulate(g, motion, 1.0 / reynolds, cycles * period, options=o)
        out[name] = hover_cycle_means(res, motion, period, cycles - 1)
        out[name]["grid"] = [g.n_mu + 1, g.n_theta]
        results.append(res)
    checks = []
    for key, label in (("cv_mean", "mean vertical C"), ("cd_mean", "mean drag C")):
        a, b = out["default"][key], out["fine"][key]
        rel = abs(a - b) / abs(b)
        out[f"{key}_change"] = rel
        checks.append(Check(f"{label} change", rel, 0.0, 0.02, "< 2 %"))
    out["reynolds"] = reynolds
    out["cycles"] = cycles
    return out, tuple(checks), results


_CASE_FUNCS: dict[str, Callable] = {
    "cylinder-re40": cylinder_re40,
    "cylinder-re100": cylinder_re100,
    "ellipse-translation": ellipse_translation,
    "convergence": convergence,
}


# -- figures ----------------------------------------------------------------------------------
def _vorticity_axes(ax, res: FlowResult, extent):
    g, s = res.grid, res.final
    z = g.z * np.exp(1j * s.frame.angle)
    z = np.concatenate([z, z[:, :1]], axis=1)
    w = np.concatenate([s.omega, s.omega[:, :1]], axis=1)
    lim = 5.0
    ax.contourf(
        z.real,
        z.imag,
        np.clip(w, -lim, lim),
        levels=np.linspace(-lim, lim, 20),  # even count: zero inside a band, no noise stripes
        cmap="RdBu_r",
        extend="both",
    )
    ax.fill(z[0].real, z[0].imag, color="0.3")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_title(f"vorticity around the section (section-centred axes), t = {s.t:.1f}")


def _figure(case: str, values: dict, results, path: str) -> str:
    from matplotlib.figure import Figure

    if results is None:  # the vortex-lattice cases: numbers only
        return None
    fig = Figure(figsize=(11, 4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    if case in ("cylinder-re40", "cylinder-re100"):
        c = results.coefficients(1.0, 1.0)
        ax1.plot(c["t"], c["cx"], label="$C_D$")
        ax1.plot(c["t"], c["cy"], label="$C_L$")
        lo = 1.50 if case == "cylinder-re40" else 1.30
        hi = 1.62 if case == "cylinder-re40" else 1.40
        ax1.axhspan(lo, hi, color="C0", alpha=0.2, label="accepted $C_D$")
        ax1.set_ylim(-1.0, 3.0)
        ax1.set_xlabel("$tU/D$")
        ax1.legend()
        _vorticity_axes(ax2, results, (-1.5, 6.0, -2.0, 2.0))
    elif case == "ellipse-translation":
        a = np.linspace(0.0, 90.0, 91)
        fl, fd = 1.2 * np.sin(np.radians(2 * a)), 1.4 - np.cos(np.radians(2 * a))
        for f, key, col in ((fl, "cl", "C0"), (fd, "cd", "C1")):
            ax1.fill_between(a, 0.75 * f, 1.25 * f, color=col, alpha=0.2)
            ax1.plot(a, f, color=col, lw=1)
            ax1.plot(values["alpha_deg"], values[key], "o", color=col, label=key.upper())
        ax1.set_xlabel("angle of attack (deg)")
        ax1.set_title("Wang et al. 2004 fit ±25 % (bands), ours (dots)")
        ax1.legend()
        _vorticity_axes(ax2, results[len(results) // 2], (-3.0, 6.0, -2.5, 2.5))
    else:
        for res, name in zip(results, ("default", "fine")):
            c = res.coefficients(1.0, res.grid.chord)
            ax1.plot(c["t"], c["cy"], label=f"vertical, {name}")
            ax1.plot(c["t"], c["cx"], "--", label=f"horizontal, {name}")
        ax1.set_xlabel("t")
        ax1.set_ylabel("force coefficient")
        ax1.legend(fontsize="small")
        _vorticity_axes(ax2, results[0], (-4.0, 4.0, -3.0, 2.0))
    fig.suptitle(case)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def validate(case: str, *, json: str | None = None, figure: str | None = None, verbose=True,
             cases=None):
    """Run a validation case of the CFD solver on its default grid.

    Parameters
    ----------
    case : str
        One of :data:`CASES`, or ``'all'``.
    json : str or None
        Path of a JSON file to write the measured values to (for ``'all'``: a directory
        path prefix is not implied; one file holds every case, keyed by case name).
    figure : str or None
        Path of the PNG figure (for ``'all'``: a directory; one ``<case>.png`` each).
    verbose : bool
        Print the table of each case.
    cases : mapping, optional
        Case name → function returning ``(values, checks, results)``; default the 2D section
        cases (:func:`periodic_flight.cfd.validate` passes the vortex-lattice cases too).

    Returns
    -------
    ValidationResult, or list of ValidationResult for ``'all'``.

    Notes
    -----
    Accepted ranges (aerodynamics §2): cylinder Re 40 C_D 1.50–1.62, L/D 2.1–2.35;
    cylinder Re 100 St 0.160–0.168, mean C_D 1.30–1.40, C_L′ 0.30–0.36; thin ellipse at
    Re 100, α = 15°–75°: C_L, C_D over chords 2–5 within 25 % of 1.2 sin 2α and 1.4 − cos 2α;
    hovering stroke: cycle-mean forces change < 2 % from the default to a finer grid and step.
    """
    funcs = _CASE_FUNCS if cases is None else cases
    if case == "all":
        out = []
        for name in funcs:
            fig = None if figure is None else os.path.join(figure, f"{name}.png")
            out.append(validate(name, figure=fig, verbose=verbose, cases=funcs))
        if json is not None:
            _write_json(json, {r.case: dict(r.values, passed=r.passed) for r in out})
        return out
    if case not in funcs:
        raise ValueError(f"unknown case {case!r}; choose from {', '.join(funcs)} or 'all'")
    start = time.perf_counter()
    values, checks, results = funcs[case]()
    elapsed = time.perf_counter() - start
    values = dict(values, elapsed_s=elapsed)
    fig_path = None if figure is None else _figure(case, values, results, figure)
    result = ValidationResult(case, checks, values, elapsed, fig_path)
    if json is not None:
        _write_json(json, dict(values, passed=result.passed))
    if verbose:
        print(result.table())
    return result


def _write_json(path: str, data: dict) -> None:
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as fh:
        _json.dump(data, fh, indent=2)
