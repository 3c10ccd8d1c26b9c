import json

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


def test_analyze_without_nearest_hover_fails_plainly(capsys):
    # the quasi-steady hawkmoth cannot carry its weight with the measured stroke (§8)
    assert main(["analyze", "hawkmoth", "--no-nearest", "--cases", "", "--no-bode",
                 "--no-figures", "--quiet", "--out", "/dev/null/never"]) == 2
    assert "carries at most" in capsys.readouterr().out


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
    out = capsys.readouterr().out
    assert "--cfd-max-cycles" in out and "max_cycles" in out
