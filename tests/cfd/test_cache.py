"""The run cache: hits without solving, corrupt entries recomputed, keys, resume."""

import dataclasses
import os
import shutil

import numpy as np
import pytest

import periodic_flight.cfd as cfd
from periodic_flight.cfd._adapter import _cache, _periodic_run

from .test_section import REST, T, hover_wing, tiny_model


@pytest.fixture
def count_solver(monkeypatch):
    calls = []
    real = _periodic_run.simulate

    def counting(*args, **kwargs):
        calls.append(kwargs.get("t0"))
        return real(*args, **kwargs)

    monkeypatch.setattr(_periodic_run, "simulate", counting)
    return calls


def _entries(path):
    return sorted(p for p in os.listdir(path) if p.endswith(".npz"))


def test_hit_returns_identical_loads_without_solving(tmp_path, count_solver):
    wing = hover_wing()
    first = tiny_model(tmp_path).section_loads(wing, T, REST)
    assert len(count_solver) == 2  # two cycles
    assert len(_entries(tmp_path)) == 1
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]  # temp files replaced
    again = tiny_model(tmp_path).section_loads(wing, T, REST)
    assert len(count_solver) == 2
    np.testing.assert_array_equal(again.loads, first.loads)
    assert again.cycles == first.cycles and again.change == first.change


def test_no_cache_writes_nothing(tmp_path, monkeypatch, count_solver):
    monkeypatch.setenv("PERIODIC_FLIGHT_CACHE", str(tmp_path / "default"))
    tiny_model(None).loads_numeric(hover_wing(), T, REST)
    assert not (tmp_path / "default").exists()
    assert _cache.default_cache_dir() == tmp_path / "default"
    assert tiny_model("default").cache_dir == str(tmp_path / "default")
    monkeypatch.delenv("PERIODIC_FLIGHT_CACHE")
    assert _cache.default_cache_dir().parts[-3:] == (".cache", "periodic_flight", "cfd")


@pytest.fixture(scope="module")
def cached_entry(tmp_path_factory):
    """One two-cycle entry, and the loads it gives."""
    path = tmp_path_factory.mktemp("entry")
    loads = tiny_model(path).loads_numeric(hover_wing(), T, REST)
    (name,) = _entries(path)
    return path / name, loads


@pytest.mark.parametrize("damage", ["truncate", "garbage", "checksum"])
def test_corrupt_entry_is_recomputed(tmp_path, count_solver, cached_entry, damage):
    wing = hover_wing()
    source, first = cached_entry
    name = source.name
    shutil.copy(source, tmp_path / name)
    path = tmp_path / name
    if damage == "truncate":  # a partial write
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    elif damage == "garbage":
        path.write_bytes(b"not an npz file")
    else:  # valid archive, one number changed: only the checksum can tell
        with np.load(path) as data:
            arrays = {k: np.array(data[k]) for k in data.files}
        arrays["last.moment"][3] += 1e-9
        np.savez(path, **arrays)
        path = tmp_path / name  # np.savez keeps the .npz name
    calls = len(count_solver)
    with pytest.warns(_cache.CacheWarning, match="recomputing"):
        again = tiny_model(tmp_path).loads_numeric(wing, T, REST)
    assert len(count_solver) == calls + 2
    np.testing.assert_array_equal(again, first)
    assert _cache.RunCache(tmp_path).load(name[:-4]) is not None  # rewritten, valid


def test_resume_continues_from_the_stored_flow(tmp_path, count_solver):
    """Two cycles cached, then three asked: one more cycle, equal to three in one run.

    Each run lands on its t_end, so the reference chains runs period by period.
    """
    wing = hover_wing()
    opts = cfd.SolverOptions(min_boundary_layer_points=0, record_every=1)
    tiny_model(tmp_path, options=opts).loads_numeric(wing, T, REST)
    calls = len(count_solver)
    with pytest.raises(cfd.CFDError, match="after 3 cycles"):
        tiny_model(tmp_path, options=opts, max_cycles=3, cycle_tol=1e-12).loads_numeric(
            wing, T, REST)
    run = tiny_model(None, options=opts).section_run(wing, np.zeros((64, 3)))
    period = run.kinematics.period
    assert count_solver[calls:] == [pytest.approx(2 * period)]  # resumed at t0 = 2 T
    entry = _cache.RunCache(tmp_path).load(_entries(tmp_path)[0][:-4])
    assert int(entry["cycles"]) == 3 and entry["changes"].shape == (2,)
    # Every cycle from rest is kept at the 256 compare phases (for phase averages).
    assert entry["samples.force"].shape == (3, 256) and int(entry["samples.first"]) == 0
    last = _periodic_run._Cycle(entry["last.phase"], entry["last.force"], entry["last.moment"])
    force, moment = last.at(_periodic_run._COMPARE)
    np.testing.assert_array_equal(entry["samples.force"][-1], force)
    np.testing.assert_array_equal(entry["samples.moment"][-1], moment)
    motion = run.kinematics.motion()
    whole = None
    for k in range(3):  # the same runs period by period, each landing on its end
        whole = cfd.simulate(run.grid, motion, run.nu, (k + 1) * period, t0=k * period,
                             moment_point=motion.pivot, options=opts,
                             initial=None if whole is None else whole.final)
    keep = whole.t >= entry["last.phase"][0] * period + 2 * period - 1e-12
    np.testing.assert_allclose(whole.force[keep], entry["last.force"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(whole.moment[keep], entry["last.moment"], rtol=1e-12,
                               atol=1e-12)


def test_key_changes_with_every_input(monkeypatch):
    run = tiny_model(None).section_run(hover_wing(), np.zeros((64, 3)))
    kin = run.kinematics
    v = kin.velocity.copy()
    v[5] += 1e-12
    w = kin.omega.copy()
    w[0] += 1e-12
    variants = [
        run,
        dataclasses.replace(run, kinematics=dataclasses.replace(kin, velocity=v)),
        dataclasses.replace(run, kinematics=dataclasses.replace(kin, omega=w)),
        dataclasses.replace(run, kinematics=dataclasses.replace(kin, period=kin.period * 1.01)),
        dataclasses.replace(run, kinematics=dataclasses.replace(kin, pivot=kin.pivot + 0.1)),
        dataclasses.replace(run, grid=cfd.ellipse_grid(thickness=0.3, n_mu=18, n_theta=32,
                                                       far_field=4)),
        dataclasses.replace(run, grid=cfd.ellipse_grid(thickness=0.25, n_mu=16, n_theta=32,
                                                       far_field=4)),
        dataclasses.replace(run, nu=run.nu * (1 + 1e-12)),
        dataclasses.replace(run, options=dataclasses.replace(run.options, cfl=0.4)),
        dataclasses.replace(run, options=dataclasses.replace(
            run.options, wall=cfd.WallVorticity.WOODS)),
    ]
    keys = [r.key() for r in variants]
    assert len(set(keys)) == len(keys)
    assert all(len(k) == 64 for k in keys)
    copy = dataclasses.replace(kin, velocity=kin.velocity.copy())
    same = dataclasses.replace(run, kinematics=copy)
    assert same.key() == run.key()
    monkeypatch.setattr(_cache, "SOLVER_VERSION", "another")
    assert run.key() != keys[0]


def test_flow_state_round_trip(tmp_path):
    grid = cfd.ellipse_grid(thickness=0.3, n_mu=16, n_theta=32, far_field=4)
    res = cfd.simulate(grid, cfd.translation(speed=1.0, alpha=0.3), 0.02, 0.2,
                       options=cfd.SolverOptions(min_boundary_layer_points=0))
    cache = _cache.RunCache(tmp_path)
    cache.store("k", _cache.state_to_arrays(res.final))
    back = _cache.state_from_arrays(cache.load("k"))
    for f in dataclasses.fields(res.final):
        a, b = getattr(res.final, f.name), getattr(back, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b, f.name
    with pytest.raises(ValueError, match="reserved"):
        cache.store("x", {"__checksum__": np.zeros(1)})
