"""Parameter sweeps (flight-model §14): the grid, the held rules, the must-hold equalities.

The sweep's nominal point against ``analyze`` (a second route through the same pipeline, in
another process), continuation against a cold trim, a resumed sweep against the whole one,
and every bad specification refused before any work.
"""

import json
import math
import shutil

import numpy as np
import pytest

from periodic_flight.aero import QuasiSteady
from periodic_flight.cli import main
from periodic_flight.flight import analyze, load_insect, sweep
from periodic_flight.flight._sweep_grid import axis, point_insect
from periodic_flight.flight._sweep_point import analyse_point, point_key
from periodic_flight.flight._units import reference_scales


class NoWork:
    """An executor that fails the test if anything is submitted."""

    def submit(self, *args, **kwargs):
        raise AssertionError("work was submitted for a bad specification")


@pytest.fixture(scope="module")
def dronefly():
    return load_insect("dronefly")


# ---- bad specifications: clear errors before any work ------------------------------------------
@pytest.mark.parametrize(("spec", "message"), [
    ("wing.mas=1x:2x:3", "did you mean 'wing.mass'"),
    ("wings.mass=1x:2x:3", "did you mean 'wing.mass'"),
    ("wing.planform=1:2:3", "not a numeric field"),
    ("wing.mass=1x:2x:0", "NUM=0 must be at least 1"),
    ("wing.mass=1x:2x:two", "must be a whole number"),
    ("wing.mass=1x:abc:3", "is not a number"),
    ("wing.mass=1x:2x", "PATH=START:STOP:NUM"),
    ("wing.mass=1x:900x:3", "non-physical"),          # wing heavier than half the body
    ("kinematics.frequency=1x:30x:3", "non-physical"),  # beyond the plausible 2000 Hz
])
def test_bad_specifications_fail_before_any_work(spec, message):
    with pytest.raises(ValueError, match=message):
        sweep("dronefly", spec, executor=NoWork(), progress=False)


def test_bad_hold_log_and_model_fail_before_any_work():
    with pytest.raises(ValueError, match="use one of"):
        sweep("dronefly", "wing.mass=1x:2x:2", hold={"wing.mass": "wings"},
              executor=NoWork(), progress=False)
    with pytest.raises(ValueError, match="not a swept field"):
        sweep("dronefly", "wing.mass=1x:2x:2", log="body.mass", executor=NoWork())
    with pytest.raises(ValueError, match="positive ends"):
        sweep("dronefly", "wing.inertia_xz=-1x:1x:3", log="wing.inertia_xz",
              executor=NoWork())
    with pytest.raises(ValueError, match="names a field twice"):
        sweep("dronefly", ["wing.mass=1x:2x:2", "wing.mass=1x:3x:2"], executor=NoWork())


def test_cli_bad_spec_is_one_line_on_stderr(capsys, tmp_path):
    rc = main(["sweep", "dronefly", "--vary", "wing.mas=1x:2x:3", "--out", str(tmp_path)])
    err = capsys.readouterr()
    assert rc == 2 and err.out == ""
    assert err.err.count("\n") == 1 and "did you mean 'wing.mass'" in err.err
    assert not (tmp_path / "cache").exists()


# ---- what follows a varied field ---------------------------------------------------------------
def test_wing_mass_scales_the_inertias_and_re_follows(dronefly):
    ax = axis("wing.mass=2x:2x:1", dronefly)
    ins = point_insect(dronefly, [ax], ax.values)
    for name in ("mass", "inertia_x", "inertia_y", "inertia_z", "inertia_xz"):
        assert getattr(ins.wing, name) == pytest.approx(2 * getattr(dronefly.wing, name),
                                                        rel=1e-14)
    assert ins.body == dronefly.body
    total = axis("wing.mass=2x:2x:1", dronefly, hold="total")
    ins = point_insect(dronefly, [total], total.values)
    assert ins.total_mass == pytest.approx(dronefly.total_mass, rel=1e-14)
    assert ins.body.pitch_inertia / ins.body.mass == pytest.approx(
        dronefly.body.pitch_inertia / dronefly.body.mass, rel=1e-14)
    stroke = axis("kinematics.stroke_amplitude=120:120:1", dronefly)
    ins = point_insect(dronefly, [stroke], stroke.values)
    assert ins.kinematics.stroke_amplitude == pytest.approx(math.radians(120))
    assert ins.kinematics.reynolds_number == pytest.approx(
        ins.wing.mean_chord * ins.reference_velocity / ins.air.kinematic_viscosity, rel=1e-14)


def test_frequency_at_constant_weight_varies_g_star_alone(dronefly):
    """flight-model §14: n × k with every mass and inertia × k² keeps W*, g* ∝ k⁻², m* ∝ k²."""
    k = 0.5
    ax = axis(f"kinematics.frequency={k}x:{k}x:1", dronefly)
    s0 = reference_scales(dronefly)
    s1 = reference_scales(point_insect(dronefly, [ax], ax.values))
    assert s1.weight_nd == pytest.approx(s0.weight_nd, rel=1e-13)
    assert s1.gravity_nd == pytest.approx(s0.gravity_nd / k ** 2, rel=1e-13)
    assert s1.mass_nd == pytest.approx(s0.mass_nd * k ** 2, rel=1e-13)
    plain = axis(f"kinematics.frequency={k}x:{k}x:1", dronefly, hold="mass")
    s2 = reference_scales(point_insect(dronefly, [plain], plain.values))
    assert s2.weight_nd == pytest.approx(s0.weight_nd / k ** 2, rel=1e-13)


# ---- the must-hold equalities ------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory):
    """Two dronefly points (nominal, then wing mass × 1.5 continued from it), on dask."""
    distributed = pytest.importorskip("distributed")
    cache = tmp_path_factory.mktemp("sweep") / "cache"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = sweep("dronefly", "wing.mass=1x:1.5x:2", executor=client.get_executor(),
                    cache=cache, progress=False)
    return res, cache


def _sorted(pairs):
    v = np.array([complex(a, b) for a, b in pairs])
    return v[np.lexsort((v.imag, v.real))]


def test_nominal_point_equals_analyze(small_sweep):
    res, _ = small_sweep
    nominal = res.records[0]
    assert nominal["status"] == "ok" and nominal["hover"] == "standard"
    assert res.settings["executor"] == "ClientExecutor"
    an = analyze("dronefly", disturbances=(), bode=False)
    st = an.stability
    for key, ref in (("floquet_exponents", st.exponents),
                     ("averaged_eigenvalues", st.averaged_eigenvalues),
                     ("cycle_mean_eigenvalues", st.cycle_mean_eigenvalues)):
        ours = _sorted(nominal[key])
        ref = ref[np.lexsort((ref.imag, ref.real))]
        assert np.max(np.abs(ours - ref)) <= 1e-8 * np.max(np.abs(ref)), key
    assert nominal["growth_ratio"] == pytest.approx(st.growth_ratio("averaged"), rel=1e-8)


def test_continuation_equals_a_cold_trim(small_sweep, dronefly):
    """The continued point against a cold trim of the same data (held-body first guess).

    Both are roots of the shooting equations to ‖G‖∞ ≤ 1e-10 (the pipeline's tolerance): the
    orbit and the Floquet exponents agree to 1e-9; the free angles only to about 1e-8
    relative (measured 1.2e-8), since a change δα shows in G as about (∂Z̄/∂α)/m* δα ≈ 0.03 δα.
    """
    res, _ = small_sweep
    second = res.records[1]
    assert second["continued"] and second["status"] == "ok"
    ax = res.axes[0]
    cold = analyse_point(point_insect(dronefly, [ax], [ax.values[1]]), QuasiSteady())
    assert np.max(np.abs(np.array(second["x0"]) - np.array(cold["x0"]))) <= 1e-9
    assert np.max(np.abs(_sorted(second["floquet_exponents"])
                         - _sorted(cold["floquet_exponents"]))) <= 1e-9
    assert np.max(np.abs(_sorted(second["averaged_eigenvalues"])
                         - _sorted(cold["averaged_eigenvalues"]))) <= 1e-9
    for name, value in second["params"].items():
        assert value == pytest.approx(cold["params"][name], rel=3e-8), name


def test_resumed_sweep_equals_the_whole(small_sweep, tmp_path):
    res, cache = small_sweep
    files = sorted(cache.glob("*.json"))
    assert len(files) == 2
    # an interrupted sweep: only the nominal point was written
    part = tmp_path / "cache"
    part.mkdir()
    first = next(f for f in files if json.loads(f.read_text())["continued"] is False)
    shutil.copy(first, part / first.name)
    again = sweep("dronefly", "wing.mass=1x:1.5x:2", workers=1, cache=part, progress=False)
    assert again.timing_s["cached"] == 1 and again.timing_s["computed"] == 1
    a, b = again.records[1], res.records[1]
    assert b["continued"] and a["continued"]  # continued from the cached neighbour
    assert _sorted(a["floquet_exponents"]) == pytest.approx(_sorted(b["floquet_exponents"]),
                                                            abs=1e-12)


def test_outputs(small_sweep, tmp_path):
    res, _ = small_sweep
    paths = res.write(tmp_path)
    header = paths["sweep.csv"].read_text().splitlines()[0].split(",")
    for column in ("wing.mass", "floquet_growth", "averaged_growth", "growth_ratio",
                   "frequency_ratio", "wing_mass_ratio", "hover", "status"):
        assert column in header
    data = json.loads(paths["sweep.json"].read_text())
    assert data["held"][0].startswith("wing.mass: body mass held")
    assert len(data["points"][0]["floquet_exponents"]) == 4
    assert {"map_axes.png", "map_nondimensional.png"} <= set(paths)
    # the wing-to-body mass ratio is 2 m_w / m_b, the dronefly's 1.28 %
    assert res.values("wing_mass_ratio")[0] == pytest.approx(2 * 0.56 / 87.76, rel=1e-12)


def test_cache_key_follows_every_model_option():
    """A model with other options must not reuse the default model's cached points."""
    ins = load_insect("dronefly")
    keys = {point_key(ins, repr(m), True)
            for m in (QuasiSteady(), QuasiSteady(munk_moment=False), QuasiSteady(n_span=16))}
    assert len(keys) == 3


def test_cli_bad_out_fails_before_any_work(capsys, tmp_path, monkeypatch):
    import periodic_flight.flight._sweep as sweep_module

    def _no_sweep(*args, **kwargs):
        raise AssertionError("the sweep must not start")

    monkeypatch.setattr(sweep_module, "sweep", _no_sweep)
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    rc = main(["sweep", "dronefly", "--vary", "wing.mass=1x:2x:3", "--out", str(a_file)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error:") and "--out" in err and len(err.splitlines()) == 1
