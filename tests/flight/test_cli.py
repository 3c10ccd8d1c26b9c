import json
import time
from importlib import resources

import pytest

from periodic_flight.cli import main


def test_insects_lists_the_builtins(capsys):
    assert main(["insects", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == ["dronefly", "hawkmoth", "hawkmoth-beta15"]
    df = rows[0]
    # U = 2 Φ n r2 and weight* of flight-model §5 table
    assert abs(df["U_m_per_s"] - 3.777) < 5e-4 and abs(df["weight_nd"] - 1.467) < 5e-4
    assert main(["insects"]) == 0
    assert "hawkmoth-beta15" in capsys.readouterr().out


def test_no_command_prints_help(capsys):
    assert main([]) == 2
    assert "insects" in capsys.readouterr().out


def test_analyze_writes_the_outputs(tmp_path, capsys):
    out = tmp_path / "df"
    assert main(["analyze", "dronefly", "--out", str(out), "--cases", "c", "--no-figures",
                 "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "oscillatory" in text and "report:" in text
    s = json.loads((out / "summary.json").read_text())
    assert s["insect"] == "dronefly" and s["trim"]["residual"] <= 1e-10
    assert list(s["disturbances"]) == ["c"]
    assert (out / "report.md").exists() and (out / "orbit.npz").exists()
    assert not list(out.glob("*.png"))


def test_analyze_without_nearest_hover_fails_plainly(tmp_path, capsys):
    # the quasi-steady hawkmoth cannot carry its weight with the measured stroke (§8)
    assert main(["analyze", "hawkmoth", "--no-nearest", "--cases", "", "--no-bode",
                 "--no-figures", "--quiet", "--out", str(tmp_path / "hm")]) == 2
    err = capsys.readouterr().err
    assert "carries at most" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "hm").exists()


def test_analyze_a_users_own_insect(tmp_path, capsys):
    """The tutorial's route: a copy of a built-in file, edited, analysed by path."""
    from importlib import resources

    src = resources.files("periodic_flight.flight").joinpath("data", "insects", "dronefly.toml")
    text = src.read_text(encoding="utf-8")
    text = text.replace('name = "dronefly"', 'name = "heavyfly"', 1)
    text = text.replace('mass = { value = 87.76e-6, unit = "kg"',
                        'mass = { value = 92.0, unit = "mg"')
    path = tmp_path / "heavyfly.toml"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["analyze", str(path), "--out", str(out), "--cases", "", "--no-bode",
                 "--no-figures", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["insect"] == "heavyfly" and s["trim"]["residual"] <= 1e-10
    # a heavier body needs more lift: larger angles of attack than the dronefly's 19.7°
    assert s["trim"]["alpha_d_deg"] > 19.8
    assert "No published results" in (out / "report.md").read_text()


def test_analyze_cfd_options_are_checked_before_any_run(capsys):
    # a bad CFD setting is refused with the flag's name, before the (minutes-long) runs
    assert main(["analyze", "dronefly", "--aero", "cfd", "--cfd-max-cycles", "1",
                 "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--cfd-max-cycles" in err and "max_cycles" in err


@pytest.mark.parametrize("args, flag", [
    (["--aero", "vortex-lattice", "--vlm-steps", "4"], "--vlm-steps"),
    (["--vlm-steps", "80"], "--vlm-steps"),
    (["--trim-tol", "1e-3"], "--trim-tol"),
    (["--aero", "vortex-lattice", "--trim-tol", "-1"], "--trim-tol"),
])
def test_analyze_numeric_options_are_checked_before_any_run(args, flag, capsys):
    # --vlm-steps only with the lattice, at least 8; --trim-tol only with a numeric model, > 0
    assert main(["analyze", "dronefly", *args, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {flag}") and "Traceback" not in err, err


def test_analyze_passes_the_numeric_options_on(tmp_path, monkeypatch):
    # --vlm-steps reaches the lattice, --trim-tol the defect correction's options
    from periodic_flight import UserInputError
    from periodic_flight.flight import _analyze

    seen = {}

    def capture(insect, **kwargs):
        seen.update(kwargs)
        raise UserInputError("stopped by the test")  # before any work

    monkeypatch.setattr(_analyze, "analyze", capture)
    assert main(["analyze", "dronefly", "--aero", "vortex-lattice", "--vlm-steps", "80",
                 "--trim-tol", "1e-3", "--quiet", "--out", str(tmp_path / "o")]) == 2
    assert seen["aero"].steps_per_cycle == 80 and seen["options"].trim_tol == 1e-3


def _dronefly_text():
    src = resources.files("periodic_flight.flight").joinpath("data", "insects", "dronefly.toml")
    return src.read_text(encoding="utf-8")


def _bad_files(tmp):
    text = _dronefly_text()
    files = {
        "list unit": text.replace('mass = { value = 0.56e-6, unit = "kg"',
                                  'mass = { value = 0.56e-6, unit = ["kg"]'),
        "400 digits": text.replace("frequency = { value = 164,",
                                   "frequency = { value = " + "1" * 400 + ","),
        "kg as mg": text.replace('mass = { value = 87.76e-6, unit = "kg"',
                                 'mass = { value = 87.76e-6, unit = "mg"'),
        "paper_trim": "paper_trim = 3\n" + text.split("[paper_trim]")[0],
    }
    paths = {}
    for key, body in files.items():
        paths[key] = tmp / (key.replace(" ", "_") + ".toml")
        paths[key].write_text(body, encoding="utf-8")
    paths["non-UTF-8"] = tmp / "latin1.toml"
    paths["non-UTF-8"].write_bytes(b'name = "caf\xe9"\n' + text.encode())
    return paths


@pytest.mark.parametrize("case", ["unknown name", "missing file", "list unit", "400 digits",
                                  "kg as mg", "paper_trim", "non-UTF-8", "out is a file",
                                  "out below a file", "bad hover file"])
def test_user_errors_are_one_line_on_stderr(case, tmp_path, capsys, monkeypatch):
    """issue 15: every user error is one stderr line with status 2, before any work."""
    from periodic_flight.flight import _analyze

    def never(*a, **k):
        raise AssertionError("the analysis must not start")

    files = _bad_files(tmp_path)
    afile = tmp_path / "afile"
    afile.write_text("x")
    args = {"unknown name": ["dronfly"], "missing file": [str(tmp_path / "none.toml")],
            "out is a file": ["dronefly", "--out", str(afile)],
            "out below a file": ["dronefly", "--out", str(afile / "sub")],
            "bad hover file": ["dronefly", "--hover", str(afile)],
            }.get(case) or [str(files[case])]
    if case.startswith("out"):
        monkeypatch.setattr(_analyze, "analyze", never)
    if "--out" not in args:
        args += ["--out", str(tmp_path / "o")]
    rc = main(["analyze", *args, "--quiet", "--cases", "", "--no-bode", "--no-figures"])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    word = {"unknown name": "dronfly", "missing file": "none.toml", "non-UTF-8": "latin1.toml",
            "out is a file": "--out", "out below a file": "--out", "bad hover file": "afile",
            "list unit": "wing.mass", "400 digits": "kinematics.frequency",
            "kg as mg": "body.mass", "paper_trim": "paper_trim"}[case]
    assert word in err
    assert not (tmp_path / "o").exists()


def test_a_wingbeat_too_slow_for_the_body_ends_within_the_limit(tmp_path, capsys):
    """issue 15: a 1 Hz wingbeat hung analyze; now it ends with a clear error.

    The dronefly's data at 1 Hz with masses and inertias scaled by 1/164² (so that the
    weight coefficient stays plausible) and Re matched: one CVODES integration over a
    wingbeat then takes minutes.
    """
    import re

    lines, section = [], None
    for line in _dronefly_text().splitlines():
        m = re.match(r"\[(\w+)\]", line)
        section = m.group(1) if m else section
        m = re.match(r'(\w+) = \{ value = ([0-9.e+-]+), unit = "(kg|kg m\^2)"', line)
        if m and section in ("wing", "body"):
            line = line.replace(f"value = {m.group(2)}",
                                f"value = {float(m.group(2)) / 164.0 ** 2:.6e}", 1)
        line = line.replace("frequency = { value = 164,", "frequency = { value = 1,")
        line = line.replace("reynolds_number = { value = 782,",
                            "reynolds_number = { value = 4.77,")
        lines.append(line)
    path = tmp_path / "slowfly.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    start = time.perf_counter()
    rc = main(["analyze", str(path), "--max-integration-time", "4", "--quiet", "--cases", "",
               "--no-bode", "--no-figures", "--out", str(tmp_path / "o")])
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    assert rc == 2 and "time limit" in err and "--max-integration-time" in err
    assert len(err.strip().splitlines()) == 1
    assert elapsed < 40  # 4 s of trim, the rest is building the model


# ---- triage: the user's mistakes are one line, the package's own bugs keep their traceback --
@pytest.mark.parametrize("extra, words", [
    (["--hold", "wing.mass"], ["--hold wing.mass", "write PATH=RULE"]),
    (["--workers", "0"], ["--workers 0", "use 1 or more"]),
    (["--aero", "quasi-stedy"], ["aero='quasi-stedy'", "use one of"]),
    (["--vary", "wing.mass=1x:2x:0"], ["NUM=0", "at least 1"]),
    (["--vary", "air.kinematic_viscosity=0:2e-5:3"], ["kinematic_viscosity = 0", "> 0"]),
    (["--vary", "kinematics.reynolds_number=0x:1x:2"], ["reynolds_number = 0", "> 0"]),
])
def test_a_users_mistake_is_one_line_naming_the_field_and_the_fix(extra, words, tmp_path,
                                                                   capsys, monkeypatch):
    from periodic_flight.flight import _sweep as sweep_module

    def never(*a, **k):
        raise AssertionError("no point may be computed")

    monkeypatch.setattr(sweep_module, "run_chain", never)
    vary = [] if "--vary" in extra else ["--vary", "wing.mass=1x:2x:2"]
    rc = main(["sweep", "dronefly", *vary, *extra, "--out", str(tmp_path / "o"), "--quiet"])
    out, err = capsys.readouterr()
    assert rc == 2 and out == "" and "Traceback" not in err
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1, err
    for word in words:
        assert word in err


@pytest.mark.parametrize("command", ["analyze", "sweep"])
@pytest.mark.parametrize("bug", [ValueError("bug"), OSError("bug"), KeyError("bug")])
def test_an_internal_error_keeps_its_traceback(command, bug, tmp_path, capsys, monkeypatch):
    """A ValueError (or OSError) from the package's own code is no user error: it is shown."""
    from periodic_flight.flight import _analyze
    from periodic_flight.flight import _sweep as sweep_module

    def broken(*a, **k):
        raise bug

    monkeypatch.setattr(_analyze, "analyze", broken)
    monkeypatch.setattr(sweep_module, "sweep", broken)
    args = (["analyze", "dronefly", "--quiet", "--cases", "", "--no-bode"]
            if command == "analyze" else ["sweep", "dronefly", "--vary", "wing.mass=1x:2x:2"])
    rc = main([*args, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 1
    assert "Traceback (most recent call last)" in err and f"{type(bug).__name__}: " in err
    assert "in broken" in err  # the frame that raised it
    assert err.strip().splitlines()[-1].startswith("internal error: this is a bug in "
                                                   "periodic_flight")
    assert not (tmp_path / "o").exists()


def test_user_error_classes_are_precise():
    from periodic_flight import UserInputError
    from periodic_flight.aero import TabulatedDataError
    from periodic_flight.cli import user_errors
    from periodic_flight.flight import InsectDataError, TrimError

    caught = user_errors()
    for cls in (UserInputError, InsectDataError, TabulatedDataError, TrimError,
                FileNotFoundError, PermissionError, IsADirectoryError):
        assert issubclass(cls, caught), cls
    for cls in (ValueError, OSError, KeyError, TypeError, RuntimeError, UnicodeDecodeError):
        assert not issubclass(cls, caught), cls
    assert issubclass(UserInputError, ValueError)  # callers catching ValueError still do
