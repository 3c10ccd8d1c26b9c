"""``periodic-flight insects`` and ``periodic-flight analyze``.

``periodic-flight insects`` lists the built-in insects with their main data (``--json``: the
same as JSON). ``periodic-flight analyze INSECT [--aero quasi-steady] [--out DIR]`` trims the
insect (or reuses ``--hover FILE``), builds the LTP and both LTI models, runs the Floquet
analysis, the disturbance cases of §12 and the Bode comparison, prints a short table and writes
``summary.json``, ``report.md``, the figures (PNG) and ``orbit.npz`` to DIR. DIR is checked
before any work and filled all at once; errors are one line on stderr (status 2, see
:func:`periodic_flight.cli.main`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

__all__ = ["register"]


def _insects(args: argparse.Namespace) -> int:
    from ._insect import builtin_insects, load_insect
    from ._units import reference_scales

    rows = []
    for name in builtin_insects():
        ins = load_insect(name)
        sc = reference_scales(ins)
        k = ins.kinematics
        rows.append({
            "name": name,
            "description": ins.description,
            "stroke_amplitude_deg": math.degrees(k.stroke_amplitude),
            "frequency_hz": k.frequency,
            "stroke_plane_deg": math.degrees(k.stroke_plane_angle),
            "reynolds": k.reynolds_number,
            "U_m_per_s": sc.velocity,
            "weight_nd": sc.weight_nd,
        })
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"{'insect':<17} {'Φ (deg)':>8} {'n (Hz)':>7} {'β (deg)':>8} {'Re':>6} "
          f"{'U (m/s)':>8} {'weight*':>8}  description")
    for r in rows:
        print(f"{r['name']:<17} {r['stroke_amplitude_deg']:8.1f} {r['frequency_hz']:7.1f} "
              f"{r['stroke_plane_deg']:8.1f} {r['reynolds']:6.0f} {r['U_m_per_s']:8.3f} "
              f"{r['weight_nd']:8.3f}  {r['description']}")
    return 0


def _analyze(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._errors import UserInputError
    from .._staging import check_output_folder
    from ._analyze import analyze
    from ._options import NumericOptions
    from ._registry import aero_model

    cases = tuple(c for c in args.cases.split(",") if c) if args.cases else ()
    options = ({"cycle_tol": args.cfd_cycle_tol, "max_cycles": args.cfd_max_cycles}
               if args.aero == "cfd" else {})
    flags = {k: f"--cfd-{k.replace('_', '-')}" for k in options}
    if args.aero == "vortex-lattice":
        options = {"progress": not args.quiet}  # tqdm bars over the runs and the steps
        if args.vlm_steps is not None:
            options["steps_per_cycle"], flags = args.vlm_steps, {"": "--vlm-steps"}
    elif args.vlm_steps is not None:
        print("error: --vlm-steps: only with --aero vortex-lattice", file=sys.stderr)
        return 2
    try:
        aero = aero_model(args.aero, **options)
    except UserInputError as exc:
        which = " / ".join(flags.values()) or "--aero"
        print(f"error: {which}: {exc}", file=sys.stderr)
        return 2
    numeric = None
    if args.trim_tol is not None:
        if aero.symbolic:
            print("error: --trim-tol: only with a numeric model (--aero cfd or "
                  "vortex-lattice; the shooting trim of a symbolic model solves to 1e-10)",
                  file=sys.stderr)
            return 2
        try:
            numeric = NumericOptions(trim_tol=args.trim_tol)
        except ValueError as exc:
            print(f"error: --trim-tol: {exc}", file=sys.stderr)
            return 2
    name = Path(str(args.insect)).stem if str(args.insect).endswith(".toml") else args.insect
    out = Path(args.out) if args.out else Path("out") / "analyze" / name
    check_output_folder(out, what="--out")  # before the (long) analysis
    limit = args.max_integration_time
    if not limit >= 0 or math.isinf(limit):
        print(f"error: --max-integration-time: expected a number of seconds (0 for no "
              f"limit), got {limit:g}", file=sys.stderr)
        return 2
    say = None if args.quiet else (lambda m: print(f"... {m}", flush=True))
    solver = (lambda m: print(f"    {m}", flush=True)) if args.verbose else None
    an = analyze(args.insect, aero=aero, hover=args.hover, nearest=not args.no_nearest,
                 disturbances=cases, bode=not args.no_bode, progress=say,
                 max_integration_time=limit or None, solver_progress=solver, options=numeric)
    paths = an.write(out, figures=not args.no_figures)
    s = json.loads(paths["summary.json"].read_text(encoding="utf-8"))
    print(f"{an.insect.name} ({an.aero}): {an.hover_note}")
    for note in an.notes:
        print(f"  note: {note}")
    t = s["trim"]
    print(f"  trim: alpha_d {t['alpha_d_deg']:.2f} deg, alpha_u {t['alpha_u_deg']:.2f} deg, "
          f"phi_bar {t['phi_bar_deg']:.2f} deg (residual {t['residual']:.1e})")
    print(f"  {'mode':<17}{'Floquet':>22}{'averaged (§11)':>22}{'cycle mean A(t)':>22}")
    st = an.stability
    rows = {k: {m.kind: m.value for m in st.modes[k]} for k in ("floquet", "averaged",
                                                                "cycle_mean")}
    for kind in rows["floquet"]:
        cells = []
        for k in ("floquet", "averaged", "cycle_mean"):
            v = rows[k].get(kind)
            cells.append("-" if v is None else (f"{v.real:+.4f}{abs(v.imag):+.4f}j"
                                                 if v.imag else f"{v.real:+.4f}"))
        print(f"  {kind:<17}" + "".join(f"{c:>22}" for c in cells))
    for case, r in an.disturbances.items():
        e = {k: 100 * v["overall"] for k, v in r.errors.items()}
        print(f"  disturbance {case} ({r.description}): error " +
              ", ".join(f"{k} {v:.2f} %" for k, v in e.items()))
    print(f"  time: {s['timing_s'].get('total', float('nan')):.1f} s")
    print(f"report: {paths['report.md']}")
    return 0


def register(subparsers) -> None:
    """Add the flight commands to ``subparsers``."""
    from ._analyze import MAX_INTEGRATION_TIME
    from ._registry import AERO_MODELS

    p = subparsers.add_parser("insects", help="list the built-in insects",
                              description="List the built-in insects and their main data.")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_insects)

    a = subparsers.add_parser(
        "analyze", help="trim, Floquet, averaged models, disturbances, Bode of one insect",
        description="Complete hover analysis of one insect (flight-model sections 8-12): "
                    "writes summary.json, report.md, figures and orbit.npz.")
    a.add_argument("insect", help="a built-in insect (see 'periodic-flight insects') or a "
                                  "TOML file")
    a.add_argument("--aero", default="quasi-steady", choices=list(AERO_MODELS),
                   help="aerodynamic model: quasi-steady (default), cfd (2D Navier-Stokes "
                        "of the r2 section, strip similarity; minutes, cached) or "
                        "vortex-lattice (3D unsteady vortex lattice; minutes, cached)")
    a.add_argument("--cfd-cycle-tol", type=float, default=0.005,
                   help="with --aero cfd: a run is periodic when the cycle-to-cycle change of "
                        "its loads is below this (default 0.005)")
    a.add_argument("--cfd-max-cycles", type=int, default=30,
                   help="with --aero cfd: wingbeats after which a run that is not periodic "
                        "fails (default 30)")
    a.add_argument("--vlm-steps", type=int, default=None, metavar="N",
                   help="with --aero vortex-lattice: time steps per wingbeat (default 40); "
                        "finer steps make the lattice's loads smoother in the kinematics "
                        "(docs: vortex-lattice)")
    a.add_argument("--trim-tol", type=float, default=None, metavar="TOL",
                   help="with a numeric --aero: tolerance of the defect-correction trim "
                        "residual (default 1e-4, units of flight-model section 5); a looser "
                        "one is stated in the report")
    a.add_argument("--out", default=None, help="output folder (default out/analyze/INSECT)")
    a.add_argument("--cases", default="a,b,c,d",
                   help="disturbance cases of section 12, comma separated ('' for none)")
    a.add_argument("--no-nearest", action="store_true",
                   help="fail instead of using the nearest hover when the trim does not exist")
    a.add_argument("--no-bode", action="store_true", help="skip the Bode comparison")
    a.add_argument("--no-figures", action="store_true", help="write no PNG figures")
    a.add_argument("--hover", default=None, metavar="FILE",
                   help="reuse the hover of an earlier run of this insect and model (its "
                        "orbit.npz or summary.json) instead of trimming")
    a.add_argument("--max-integration-time", type=float, default=MAX_INTEGRATION_TIME,
                   metavar="SECONDS",
                   help="wall-clock limit of one integration over the wingbeat in the trim "
                        f"(default {MAX_INTEGRATION_TIME:g}; 0 for none)")
    a.add_argument("--quiet", action="store_true", help="no progress messages")
    a.add_argument("--verbose", action="store_true",
                   help="also the solver's line per Newton iteration of the trim")
    a.set_defaults(func=_analyze)
