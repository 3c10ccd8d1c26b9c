import json

import pytest

import periodic_flight.cfd as cfd
from periodic_flight.cfd._solver import _validate
from periodic_flight.cfd.vlm import _validation as vlm_validation
from periodic_flight.cli import main


def test_unknown_case_is_refused():
    with pytest.raises(ValueError, match="unknown case"):
        cfd.validate("cylinder-re1000")


def test_shedding_statistics_of_a_sine():
    import numpy as np

    t = np.linspace(0, 60, 6001)
    cl = 0.33 * np.sin(2 * np.pi * 0.165 * t + 0.3)
    cd = 1.35 + 0.01 * np.sin(4 * np.pi * 0.165 * t)
    s = cfd.shedding_statistics(t, cd, cl, periods=3)
    assert s["strouhal"] == pytest.approx(0.165, rel=1e-4)
    assert s["cl_amplitude"] == pytest.approx(0.33, rel=1e-3)
    assert s["cd_mean"] == pytest.approx(1.35, abs=1e-3)


def test_case_pipeline_on_a_coarse_grid(tmp_path, monkeypatch):
    # the real cases run on the default grids (slow tests below); here the same code path runs
    # on a coarse grid for a short time to check the table, JSON and figure plumbing
    coarse = cfd.circle_grid(n_mu=48, n_theta=48, far_field=10)
    monkeypatch.setitem(
        _validate._CASE_FUNCS, "cylinder-re40", lambda: _validate.cylinder_re40(coarse, t_end=6.0)
    )
    out = tmp_path / "v.json"
    fig = tmp_path / "figs" / "re40.png"
    res = cfd.validate("cylinder-re40", json=str(out), figure=str(fig), verbose=False)
    data = json.loads(out.read_text())
    assert set(data) >= {"cd", "recirculation_length", "passed", "elapsed_s"}
    assert data["cd"] == pytest.approx(res.values["cd"])
    assert fig.stat().st_size > 1000
    assert "C_D" in res.table() and "reference" in res.table()
    assert 1.3 < data["cd"] < 2.5  # a short run on a coarse grid: still a drag of the right size


def test_cli_validate(tmp_path, monkeypatch, capsys):
    def tiny():
        g = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.2, far_field=8)
        return _validate.ellipse_translation(
            g, alphas_deg=(45.0,), reynolds=50.0, travel=(0.2, 0.4)
        )

    monkeypatch.setitem(_validate._CASE_FUNCS, "ellipse-translation", tiny)
    out = tmp_path / "e.json"
    rc = main(
        ["cfd", "validate", "ellipse-translation", "--json", str(out), "--out", str(tmp_path)]
    )
    data = json.loads(out.read_text())
    assert rc == (0 if data["passed"] else 1)
    assert (tmp_path / "ellipse-translation.png").exists()
    assert "C_L 45 deg" in capsys.readouterr().out
    # the pressure and shear parts add up to the total (no air acceleration here)
    for key in ("cl", "cd"):
        total = data[key][0]
        assert data[f"{key}_pressure"][0] + data[f"{key}_shear"][0] == pytest.approx(total)
    assert abs(data["cd_shear"][0]) > 0.05 * abs(data["cd"][0])  # friction matters at Re 50


def test_failed_check_prints_its_reason():
    ok = _validate.Check("C_D", 1.0, 0.5, 1.5, "1 +-50%", "never shown")
    bad = _validate.Check("C_L", 2.0, 0.5, 1.5, "1 +-50%", "pressure part too high")
    table = _validate.ValidationResult("demo", (ok, bad), {}, 1.0).table()
    assert "C_L FAIL: pressure part too high" in table
    assert "never shown" not in table


# -- the validation cases on the default grids (make validate) ------------------------------
_KNOWN_FAIL = pytest.mark.xfail(
    strict=True,
    reason="C_L at 15 and 60 deg lies outside the 25 % band of the Wang et al. fit at Re 100, "
    "grid-converged (docs/cfd.rst); strict, so that a change that makes it pass is noticed",
)


@pytest.mark.slow
@pytest.mark.parametrize(
    "case",
    [pytest.param(c, marks=_KNOWN_FAIL) if c == "ellipse-translation" else c for c in cfd.CASES],
)
def test_validation_case_passes(case, tmp_path):
    res = cfd.validate(
        case, json=str(tmp_path / f"{case}.json"), figure=str(tmp_path / f"{case}.png")
    )
    assert res.passed, res.table()


def test_all_cases_write_one_json(tmp_path, monkeypatch):
    coarse = cfd.circle_grid(n_mu=32, n_theta=32, far_field=8)
    ell = cfd.ellipse_grid(n_mu=32, n_theta=48, thickness=0.25, far_field=8)
    tiny = {
        "cylinder-re40": lambda: _validate.cylinder_re40(coarse, t_end=5.5),
        "cylinder-re100": lambda: ({"strouhal": 0.0}, (), None),
        "ellipse-translation": lambda: _validate.ellipse_translation(
            ell, alphas_deg=(30.0,), reynolds=30.0, travel=(0.1, 0.4)
        ),
        "convergence": lambda: ({"cv_mean_change": 0.0}, (), None),
    }
    for name, func in tiny.items():
        monkeypatch.setitem(_validate._CASE_FUNCS, name, func)
    for name in vlm_validation.CASES:  # the vortex-lattice cases: numbers only, no figure
        monkeypatch.setitem(vlm_validation.CASES, name, lambda: ({"value": 1.0}, (), None))
    out = tmp_path / "all.json"
    results = cfd.validate("all", json=str(out), verbose=False)
    data = json.loads(out.read_text())
    assert [r.case for r in results] == list(cfd.CASES)
    assert set(data) == set(cfd.CASES)
    assert data["cylinder-re40"]["cd"] == pytest.approx(results[0].values["cd"])


def test_cli_out_naming_a_file_is_a_user_error(tmp_path, capsys):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    rc = main(["cfd", "validate", "ellipse-translation", "--out", str(a_file)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and "a_file" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
