"""``analyze`` on the vortex lattice, end to end, at a tiny resolution (plumbing and report).

2 × 3 panels, 12 steps a wingbeat, the quasi-steady hover given: not the lattice's accuracy
(``docs/vortex-lattice.rst``), but that every stage runs on it — ±Δ runs restarted from the
orbit's flow, kinematic-parameter and held-body runs in worker processes, the §12 case
simulated coupled with the flow from the orbit's periodic flow, the comparison with the base
model — and that the summary has the quasi-steady run's keys.
"""

import numpy as np
import pytest

from periodic_flight.cfd import VortexLattice
from periodic_flight.flight import FlightModel, NumericOptions, analyze, load_insect


@pytest.fixture(scope="module")
def analysis(dronefly_hover, tmp_path_factory):
    aero = VortexLattice(n_chord=2, n_span=3, steps_per_cycle=12,
                         cache=str(tmp_path_factory.mktemp("vlm")))
    model = FlightModel(load_insect("dronefly"), aero)
    return analyze(model, hover=dronefly_hover, options=NumericOptions(samples=32),
                   disturbances=("d",), bode=False)


def test_every_stage_runs_on_the_lattice(analysis, dronefly_hover):
    an = analysis
    assert an.aero == "vortex-lattice"
    roots = np.concatenate([an.stability.exponents, an.stability.averaged_eigenvalues])
    assert roots.size == 8 and np.all(np.isfinite(roots))
    d = an.disturbances["d"]
    assert d.simulated_by == "simulate"  # coupled with the lattice's flow
    assert d.nonlinear[3, 0] == pytest.approx(0.2, abs=1e-9)
    assert np.isfinite(d.errors["Floquet (LTP)"]["overall"])
    # the base model's own hover is the quasi-steady trim given (a second computation)
    c = an.comparison
    assert c.aero == "quasi-steady"
    for k in ("alpha_d", "alpha_u", "phi_bar"):
        assert c.trim.params_deg[k] == pytest.approx(dronefly_hover.params_deg[k], abs=1e-4)
    # the lattice's lift at the quasi-steady angles is of the weight's order (0.90 on this
    # tiny lattice; about 1.1 at the default 4 × 8 cosine panels)
    assert 0.8 < c.lift_ratio < 1.4


def test_summary_and_report(analysis, tmp_path):
    s = analysis.summary()
    assert set(s) >= {"insect", "aero", "hover", "trim", "floquet", "averaged", "cycle_mean",
                      "mode_structure", "disturbances", "bode", "notes", "timing_s"}
    assert s["aero"] == "vortex-lattice"
    text = analysis.report()
    assert "## vortex-lattice beside quasi-steady and the paper" in text
    assert "32.6° ± 0.6°" in text and "times the weight" in text
    paths = analysis.write(tmp_path, figures=False)
    written = paths["report.md"].read_text(encoding="utf-8")
    # the same report; the written one's timing table also has the (figures) writing time
    assert written.split("## Timing")[0] == text.split("## Timing")[0]
