import json

from periodic_flight.cli import main


def test_insects_lists_the_builtins(capsys):
    assert main(["insects", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == ["dronefly", "hawkmoth", "hawkmoth-beta15"]
    df = rows[0]
    # U = 2 Φ n r2 and weight* of the model reference §5 table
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
