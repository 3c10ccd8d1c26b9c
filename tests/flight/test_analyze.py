"""The complete analysis (`analyze`) and its outputs, on the session's dronefly hover."""

import json
import math

import numpy as np
import pytest

from periodic_flight.flight import analyze, paper_results
from periodic_flight.ltp import monodromy


@pytest.fixture(scope="module")
def analysis(dronefly_model, dronefly_hover):
    return analyze(dronefly_model, hover=dronefly_hover, disturbances=("c",), bode=True)


def test_summary_schema_and_consistency(analysis, dronefly_hover):
    s = analysis.summary()
    for key in ("insect", "aero", "trim", "orbit", "floquet", "averaged", "cycle_mean",
                "disturbances", "timing_s"):
        assert key in s
    assert s["insect"] == "dronefly" and s["aero"] == "quasi-steady"
    assert s["nearest_hover"] is None
    assert set(s["trim"]) >= {"alpha_d_deg", "alpha_u_deg", "phi_bar_deg", "residual"}
    assert s["trim"]["residual"] <= 1e-10
    assert math.isclose(s["trim"]["alpha_d_deg"], math.degrees(dronefly_hover.params["alpha_d"]))
    # multipliers are e^ρ of the exponents (period 1)
    rho = np.array([complex(r["re"], r["im"]) for r in s["floquet"]["exponents"]])
    nu = np.array([complex(r["re"], r["im"]) for r in s["floquet"]["multipliers"]])
    np.testing.assert_allclose(np.exp(rho), nu, rtol=1e-12)
    # ... and the eigenvalues of a monodromy matrix integrated here independently
    M = monodromy(analysis.sys, tol=1e-11)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(M)), np.sort_complex(nu),
                               atol=1e-8)
    # the averaged model's eigenvalues are those of its matrix
    lam = np.array([complex(r["re"], r["im"]) for r in s["averaged"]["eigenvalues"]])
    np.testing.assert_allclose(np.sort_complex(lam),
                               np.sort_complex(np.linalg.eigvals(analysis.averaged.A)),
                               atol=1e-12)
    # peak-to-peak of the orbit against a dense resampling of the dense output
    x = dronefly_hover.state(np.linspace(0.0, 1.0, 4001))
    ptp = s["orbit"]["peak_to_peak"]
    np.testing.assert_allclose([ptp["u"], ptp["w"], ptp["q"], math.radians(ptp["theta_deg"])],
                               np.ptp(x, axis=1), rtol=2e-3)
    assert s["mode_structure"]["floquet"] == ["oscillatory", "fast subsidence",
                                              "slow subsidence"]
    json.dumps(s)  # JSON-ready


def test_bode_summary(analysis):
    b = analysis.summary()["bode"]
    assert b["input"] == "dphi_bar" and b["outputs"] == ["u", "q"]
    for g in b["gap_db"].values():
        # the dronefly's averaged model is close to the LTP fundamental (measured 0.2 dB)
        assert 0 <= g["max_abs_db"] < 1.0 and g["at_omega"] <= np.pi
    # the dronefly's body hardly oscillates within a wingbeat (0.4° of pitch): its sidebands
    # stay far below the fundamental, and the averaged model is close to it at low frequency
    assert all(g["max_sideband_over_peak_fundamental_db"] < -20 for g in b["gap_db"].values())


def test_write_outputs(analysis, tmp_path):
    paths = analysis.write(tmp_path, figures=True)
    for stem in ("orbit", "stability", "floquet_modes", "bode", "disturbance_c"):
        assert paths[stem].exists() and paths[stem].stat().st_size > 10_000
    s = json.loads(paths["summary.json"].read_text())
    assert s["trim"] == analysis.summary()["trim"]
    assert "figures" in s["timing_s"]
    with np.load(paths["orbit.npz"]) as d:
        assert d["states"].shape[0] == 4 and d["t"].size == d["states"].shape[1]
        np.testing.assert_allclose(d["monodromy"], analysis.stability.floquet.monodromy)
    report = paths["report.md"].read_text()
    assert "31.8°" in report  # the paper's α_d beside ours
    assert "cycle mean of A(t)" in report and "averaged (§11)" in report
    assert "standard trim" in report


def test_paper_results():
    p = paper_results("dronefly")
    assert p["trim"]["alpha_d_deg"] == 31.8
    assert p["floquet"][0] == complex(0.0476, 0.0961)
    assert paper_results("no-such-insect") == {}


def test_results_are_read_only(analysis):
    with pytest.raises(TypeError):
        analysis.bode["gap_db"]["u"]["max_abs_db"] = 0.0
    with pytest.raises(ValueError):
        analysis.disturbances["c"].nonlinear[0, 0] = 1.0


def test_unknown_aero_model():
    with pytest.raises(ValueError, match="aero="):
        analyze("dronefly", aero="no-such-model")


def test_numeric_models_go_the_numeric_route(analysis, dronefly_model, dronefly_hover,
                                             monkeypatch):
    """`aero="cfd"` is the section flow solver; a numeric model is trimmed by defect
    correction (``trim`` with the options), never by the nearest-hover search, and its
    disturbance cases go to the coupled simulation (it has flow memory)."""
    import dataclasses

    import periodic_flight.flight._analyze as pipeline
    from periodic_flight.cfd import SectionCFD
    from periodic_flight.flight import NumericOptions, aero_model

    cfd = aero_model("cfd")
    assert isinstance(cfd, SectionCFD) and not cfd.symbolic and cfd.memory
    seen = {}

    def fake_trim(model, **kw):
        seen.update(kw, model=model)
        return dronefly_hover

    def fake_disturbances(model, hover, **kw):
        seen["disturbances"] = kw["cases"]
        return {}

    def no_nearest(model):
        raise AssertionError("the nearest hover of a numeric model")

    monkeypatch.setattr(pipeline, "trim", fake_trim)
    monkeypatch.setattr(pipeline, "nearest_hover", no_nearest)
    monkeypatch.setattr(pipeline, "linearize", lambda model, hover, options: analysis.sys)
    monkeypatch.setattr(pipeline, "averaged_model",
                        lambda model, hover, options: analysis.averaged)
    monkeypatch.setattr(pipeline, "disturbance_responses", fake_disturbances)
    model = dataclasses.replace(dronefly_model, aero=cfd)
    options = NumericOptions(samples=64)
    an = analyze(model, bode=False, options=options, compare=False)
    assert seen["model"].aero is cfd and seen["options"] is options
    assert tuple(seen["disturbances"]) == ("a", "b", "c", "d")
    # named as on the command line, and what it cannot do is said, not dropped silently
    assert an.aero == "cfd" and an.summary()["aero"] == "cfd"
    assert any("nearest hover" in n for n in an.notes)
    with pytest.raises(ValueError, match="case="):
        analyze(model, disturbances="gusty")


def test_aero_models_by_name():
    """The registry: each name builds its model, whose declared name is that name."""
    from periodic_flight.flight import AERO_MODELS, aero_model

    for name in AERO_MODELS:
        assert aero_model(name).name == name
    with pytest.raises(ValueError, match="aero="):
        aero_model("no-such-model")
