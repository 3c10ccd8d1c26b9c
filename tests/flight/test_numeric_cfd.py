"""The numeric analysis with the real section flow, end to end, on a tiny grid (plumbing).

Tiny grid (25 x 48 nodes, thickness 0.3; the Re-100 demonstration insect), two cycles per
run, the hover given (the quasi-steady trim): not the flow's accuracy, but that every stage
of ``analyze`` runs on ``SectionCFD``: ±Δ runs, kinematic-parameter and held-body runs
in worker processes (``loads_many``), and the §12 cases simulated coupled with the flow,
started on the orbit run's periodic flow.
"""

from pathlib import Path

import numpy as np
import pytest

import periodic_flight.cfd as cfd
from periodic_flight.aero import QuasiSteady
from periodic_flight.flight import FlightModel, NumericOptions, analyze, load_insect, trim

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def analysis(tmp_path_factory):
    insect = load_insect(EXAMPLES / "dronefly-re100.toml")  # Re 100: stable on a tiny grid
    hover = trim(FlightModel(insect, QuasiSteady()))
    grid = cfd.ellipse_grid(thickness=0.3, n_mu=24, n_theta=48, far_field=8)
    aero = cfd.SectionCFD(grid=grid, options=cfd.SolverOptions(min_boundary_layer_points=0),
                          cache=str(tmp_path_factory.mktemp("cfd")), samples=64,
                          cycle_tol=1e9, max_cycles=2)
    model = FlightModel(insect, aero)
    return analyze(model, hover=hover, options=NumericOptions(samples=32), disturbances=("d",),
                   bode=False, nearest=False, compare=False)


def test_every_stage_runs_on_the_section_flow(analysis):
    an = analysis
    assert an.aero == "cfd" and not an.notes
    roots = np.concatenate([an.stability.exponents, an.stability.averaged_eigenvalues])
    assert roots.size == 8 and np.all(np.isfinite(roots))
    assert set(an.disturbances) == {"d"}
    d = an.disturbances["d"]
    assert d.simulated_by == "simulate"  # the coupled flow simulation, not CVODES
    # the pitch disturbance is in the coupled simulation from its first sample
    assert d.nonlinear[3, 0] == pytest.approx(0.2, abs=1e-9)
    errors = d.errors["Floquet (LTP)"]
    assert np.isfinite(errors["overall"]) and errors["overall"] > 0.0
