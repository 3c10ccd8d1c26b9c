"""The run cache: hits without solving, corrupt entries recomputed, keys, resume."""

import dataclasses
import os
import shutil
import threading
import warnings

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


def _damage_header(data: bytes) -> bytes:
    """A header's length cut inside its dict (numpy's parser: tokenize.TokenError).

    The array of the (2, 256) compare-phase samples: in a member over 4 kB numpy parses
    the header before zipfile reaches the end of the member and tests its CRC.
    """
    magic = data.index(b"\x93NUMPY\x01\x00", data.index(b"samples.force.npy"))
    text = magic + 10  # the header: {'descr': '<i8', 'fortran_order': ...}
    cut = data.index(b"',", text) + 1 - text  # ends after the dtype: the brace never closes
    return data[:magic + 8] + cut.to_bytes(2, "little") + data[magic + 10:]


def _damage_compression(data: bytes) -> bytes:
    """An unknown compression method in the zip directory (zipfile: NotImplementedError)."""
    at = data.index(b"PK\x01\x02") + 10  # the first central-directory record's method
    return data[:at] + b"\x63\x00" + data[at + 2:]


@pytest.mark.parametrize("damage", ["truncate", "garbage", "checksum", "header",
                                    "compression"])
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
    elif damage == "header":  # before: tokenize.TokenError, and every rerun failed
        path.write_bytes(_damage_header(path.read_bytes()))
    elif damage == "compression":  # before: NotImplementedError
        path.write_bytes(_damage_compression(path.read_bytes()))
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
    np.testing.assert_array_equal(whole.force[keep], entry["last.force"])  # bit for bit
    np.testing.assert_array_equal(whole.moment[keep], entry["last.moment"])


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


# ---- issue #15: any damage recomputed, never a shorter history, resumed runs bit-identical --
def _small_entry():
    """An entry of the real layout (history, last cycle, flow state), with tiny arrays."""
    grid = cfd.ellipse_grid(thickness=0.3, n_mu=8, n_theta=8, far_field=4)
    motion = cfd.translation(speed=1.0, alpha=0.3)
    state = cfd.simulate(grid, motion, 0.05, 0.05,
                         options=cfd.SolverOptions(min_boundary_layer_points=0)).final
    hist = _periodic_run._History(cycles=2, changes=[0.5], state=state,
                                  last=_periodic_run._Cycle(np.linspace(0, 1, 5),
                                                            np.arange(5) * (1 + 1j),
                                                            np.arange(5.0)))
    hist.force = [np.ones(256, complex), np.full(256, 2 + 1j)]
    hist.moment = [np.ones(256), np.zeros(256)]
    arrays = hist.arrays()  # the 256 compare phases cut to 4: the bytes are the same kind
    arrays.update({"samples.force": arrays["samples.force"][:, :4],
                   "samples.moment": arrays["samples.moment"][:, :4]})
    return arrays


def _fuzz(tmp_path, positions):
    """Flip one byte at each position: a CacheWarning and None, or the identical arrays."""
    cache = _cache.RunCache(tmp_path)
    reference = _small_entry()
    cache.store("k", reference)
    data = cache.path("k").read_bytes()
    rng = np.random.default_rng(15)
    harmless = 0
    for at in positions:
        damaged = bytearray(data)
        damaged[at] ^= int(rng.integers(1, 256))
        cache.path("k").write_bytes(bytes(damaged))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            got = cache.load("k")  # never raises
        if got is None:
            assert [w.category for w in caught] == [_cache.CacheWarning], at
            continue
        assert not caught, at  # a byte numpy and zipfile ignore: the data are intact
        assert got.keys() == reference.keys(), at
        for name, a in reference.items():
            assert np.array_equal(got[name], a) and got[name].dtype == np.asarray(a).dtype
        harmless += 1
    return len(data), harmless


def test_single_byte_corruptions_warn_sample(tmp_path):
    """200 seeded positions of a small entry (every byte: the slow test below).

    Before, 0.3 % of single-byte XORs raised NotImplementedError or TokenError from
    ``load`` (and the entry was never replaced, so every rerun failed). About 19 % of the
    bytes of this small entry (zip timestamps, name lengths of local headers, padding) do
    not change the data: then the identical arrays come back, without a warning.
    """
    size = len(_cache.RunCache(tmp_path / "probe").store("k", _small_entry()).read_bytes())
    positions = np.random.default_rng(0).choice(size, 200, replace=False)
    _, harmless = _fuzz(tmp_path, positions)
    assert 0 < harmless < 100


@pytest.mark.slow
def test_single_byte_corruptions_warn_every_byte(tmp_path):
    size = len(_cache.RunCache(tmp_path / "probe").store("k", _small_entry()).read_bytes())
    _, harmless = _fuzz(tmp_path, range(size))
    assert harmless < 0.3 * size


def test_entry_never_replaced_by_fewer_cycles(tmp_path):
    cache = _cache.RunCache(tmp_path)
    longer = {**_small_entry(), "cycles": np.array(5)}
    cache.store("k", longer)
    cache.store("k", _small_entry())  # a slow writer with 2 cycles, started earlier
    assert int(cache.load("k")["cycles"]) == 5
    cache.store("k", {**_small_entry(), "cycles": np.array(6)})
    assert int(cache.load("k")["cycles"]) == 6
    # a damaged longer entry is no history to keep: replaced
    path = cache.path("k")
    path.write_bytes(path.read_bytes()[:-100])
    cache.store("k", _small_entry())
    assert int(cache.load("k")["cycles"]) == 2


def test_concurrent_writers_keep_the_longest_history(tmp_path):
    cache = _cache.RunCache(tmp_path)
    base = _small_entry()
    counts = np.random.default_rng(1).permutation(np.arange(1, 33))

    def write(chunk):
        for c in chunk:
            _cache.RunCache(tmp_path).store("k", {**base, "cycles": np.array(c)})

    threads = [threading.Thread(target=write, args=(counts[i::4],)) for i in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert int(cache.load("k")["cycles"]) == 32


def test_resumed_flow_is_bit_identical_to_an_uninterrupted_one():
    """A resumed run builds a fresh step; it must factorise as the running one did.

    Before, a step shortened to land on t_end reused the previous landing's factorisation
    when the two steps agreed to 1e-9: a run that had gone on differed from a resumed one.
    """
    grid = cfd.ellipse_grid(thickness=0.3, n_mu=16, n_theta=32, far_field=4)
    motion, nu = cfd.translation(speed=1.0, alpha=0.3), 0.05
    opts = cfd.SolverOptions(min_boundary_layer_points=0)
    period = 0.3337  # not a multiple of the step: each run lands with a shortened step

    def chain(resume_at):
        step, res = cfd.stepper(grid, motion, nu, opts), None
        for k in range(8):
            if k == resume_at:  # what a resumed run does: a new step from the stored state
                step = cfd.stepper(grid, motion, nu, opts)
            res = cfd.simulate(grid, motion, nu, (k + 1) * period, t0=k * period,
                               options=opts, step=step,
                               initial=None if res is None else res.final)
        return res.final

    run = chain(None)
    for k in (4, 5, 6):
        resumed = chain(k)
        np.testing.assert_array_equal(resumed.omega, run.omega)
        np.testing.assert_array_equal(resumed.psi, run.psi)
        assert resumed.t == run.t and resumed.circulation_out == run.circulation_out
