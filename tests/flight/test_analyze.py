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


def test_report_timing_sums_like_the_summary(analysis, tmp_path):
    # issue 15: the report's table summed to 118.6 s while summary.json said 140.7 s (the
    # figures were timed in one and not the other)
    paths = analysis.write(tmp_path, figures=True)
    s = json.loads(paths["summary.json"].read_text())
    rows = {}
    for line in paths["report.md"].read_text().split("## Timing")[1].splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 2 and cells[1].replace(".", "").isdigit():
            rows[cells[0]] = float(cells[1])
    assert set(rows) == set(s["timing_s"])
    assert rows["total"] == pytest.approx(s["timing_s"]["total"], abs=0.006)
    stages = sum(v for k, v in rows.items() if k != "total")
    assert stages == pytest.approx(rows["total"], rel=0.02, abs=0.05)


def test_a_failed_write_leaves_nothing(analysis, tmp_path, monkeypatch):
    from periodic_flight.flight import _report

    out = tmp_path / "df"

    def broken(an, **kw):
        raise RuntimeError("disk full")

    monkeypatch.setattr(_report, "report", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        analysis.write(out, figures=False)
    assert not out.exists() and list(tmp_path.iterdir()) == []
    # an earlier result in the folder stays whole
    monkeypatch.undo()
    analysis.write(out, figures=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    monkeypatch.setattr(_report, "report", broken)
    with pytest.raises(RuntimeError):
        analysis.write(out, figures=False)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["df"]


def test_output_folder_checks(tmp_path):
    from periodic_flight._staging import check_output_folder

    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(ValueError, match="existing file"):
        check_output_folder(afile)
    with pytest.raises(ValueError, match="is a file, so no folder"):
        check_output_folder(afile / "sub" / "deeper")
    assert check_output_folder(tmp_path / "new" / "dir") == tmp_path / "new" / "dir"
    assert not (tmp_path / "new").exists()  # checking creates nothing


def test_hover_note_for_a_hover_at_other_kinematics(dronefly_model, dronefly_hover):
    # issue 15: a hover trimmed at a changed stroke amplitude was reported as "standard
    # trim with the measured kinematics"
    from periodic_flight.flight import trim

    phi = dronefly_model.insect.kinematics.stroke_amplitude
    other = trim(dronefly_model, fixed={"stroke_amplitude": 1.02 * phi},
                 x0=dronefly_hover.x0, params={k: dronefly_hover.params[k]
                                               for k in dronefly_hover.free})
    an = analyze(dronefly_model, hover=other, disturbances=(), bode=False)
    assert "standard trim with the measured kinematics" not in an.hover_note.replace(
        "not the standard trim with the measured kinematics", "")
    assert "stroke_amplitude 107.1° → 109.2°" in an.hover_note
    assert an.hover_note in an.report() and an.summary()["hover"] == an.hover_note


def test_hover_from_an_earlier_run(analysis, dronefly_model, tmp_path):
    """issue 14 item 5: analyze(..., hover=FILE) gives the numbers of the run that wrote it."""
    from periodic_flight.aero import QuasiSteady
    from periodic_flight.flight import FlightModel, load_insect

    paths = analysis.write(tmp_path, figures=False)
    for kind in ("orbit.npz", "summary.json"):
        again = analyze(dronefly_model, hover=str(paths[kind]), disturbances=(), bode=False)
        assert again.trim.iterations == 0  # Newton stopped on the stored root
        np.testing.assert_allclose(again.trim.x0, analysis.trim.x0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(again.stability.exponents, analysis.stability.exponents,
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(again.stability.averaged_eigenvalues,
                                   analysis.stability.averaged_eigenvalues, rtol=0, atol=1e-9)
        assert again.hover_note == analysis.hover_note
    with pytest.raises(ValueError, match="not of 'hawkmoth'"):
        analyze("hawkmoth", hover=paths["orbit.npz"], disturbances=(), bode=False)
    other = FlightModel(load_insect("dronefly"), QuasiSteady(munk_moment=False))
    with pytest.raises(ValueError, match="other insect data or model settings"):
        analyze(other, hover=paths["summary.json"], disturbances=(), bode=False)
    with pytest.raises(FileNotFoundError, match="not found"):
        analyze(dronefly_model, hover=tmp_path / "nothing.npz")
    (tmp_path / "bad.json").write_text("[1, 2]")
    with pytest.raises(ValueError, match="no 'hover_record'"):
        analyze(dronefly_model, hover=tmp_path / "bad.json")
    # a nearest-hover entry with a key missing: the promised ValueError, not a KeyError
    import json

    data = json.loads(paths["summary.json"].read_text(encoding="utf-8"))
    data["hover_record"]["nearest"] = {"vary": "stroke_amplitude"}
    (tmp_path / "cut.json").write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ValueError, match="malformed hover record"):
        analyze(dronefly_model, hover=tmp_path / "cut.json")
    # damaged values: the user's error (UserInputError), checked before any solve
    from periodic_flight import UserInputError

    good = json.loads(paths["summary.json"].read_text(encoding="utf-8"))["hover_record"]
    damaged = {"free": ["bogus", "alpha_u", "phi_bar"], "x0": [0.0, 0.0],
               "params_rad": {"alpha_d": "abc"}}
    damaged = [dict(good, **{k: v}) for k, v in damaged.items()]
    damaged += [dict(good, free="alpha_d"), dict(good, x0=[None] * 4),
                dict(good, free=["alpha_d"] * 3), dict(good, free=[]),
                dict(good, params_rad=dict(good["params_rad"], beta=0.1))]
    for k, rec in enumerate(damaged):
        (tmp_path / f"d{k}.json").write_text(json.dumps({"hover_record": rec}),
                                             encoding="utf-8")
        with pytest.raises(UserInputError, match="malformed hover record"):
            analyze(dronefly_model, hover=tmp_path / f"d{k}.json")


def test_truncation_warning_is_surfaced(analysis):
    # issue 15: the harmonic-transfer truncation estimate (1e-3 here) was in no output
    rel = analysis.bode["htf_relative_truncation_estimate"]
    assert rel > 1e-6
    notes = [n for n in analysis.notes if "truncation-error estimate" in n]
    assert len(notes) == 1 and f"{rel:.1e}" in notes[0]
    assert notes[0] in analysis.report() and notes[0] in analysis.summary()["notes"]


def test_report_split_of_M_u(analysis, dronefly_model, dronefly_hover):
    """The report's split of ∂M̄/∂u at the dronefly hover is what the three terms give."""
    from periodic_flight.aero import ForceCoefficients, QuasiSteady
    from periodic_flight.flight import FlightModel, averaged_derivatives
    from periodic_flight.flight._report import DRONEFLY_M_U_SPLIT

    zero = ForceCoefficients(lift=(0.0, 0.0, 0.0, 0.0), drag=(0.0, 0.0, 0.0, 0.0), name="0")
    terms = {"translation": QuasiSteady(rotational=False, added_mass="none"),
             "rotation": QuasiSteady(coefficients=zero, added_mass="none"),
             "Munk moment": QuasiSteady(coefficients=zero, rotational=False)}
    total = analysis.averaged.derivatives.state_derivatives[2, 0]
    for name, aero in terms.items():
        d = averaged_derivatives(FlightModel(dronefly_model.insect, aero), dronefly_hover)
        assert d.state_derivatives[2, 0] == pytest.approx(DRONEFLY_M_U_SPLIT[name], abs=5e-4)
    assert sum(DRONEFLY_M_U_SPLIT.values()) == pytest.approx(total, abs=1e-3)
    text = analysis.report()
    assert "+0.74 translation, +1.01 rotation, +0.52 Munk moment (of +2.27" in text
    assert f"∂M̄/∂u = {total:+.2f}" in text and "Kirchhoff's impulse form" in text
