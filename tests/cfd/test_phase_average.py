"""Phase averaging of section flows that never become periodic (``run_periodic(average=...)``).

The solver is replaced by a stand-in whose cycle k is a known periodic signal plus per-cycle
offsets of known statistics (i.i.d. or AR(1)), drawn from a seeded table indexed by k, so
that interrupted and resumed runs see the same cycles. Standard errors are checked against
σ/√N and the exact variance of the mean of an AR(1) sequence.
"""

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import periodic_flight.cfd as cfd
from periodic_flight.cfd._adapter import _cache, _periodic_run
from periodic_flight.cfd._adapter._periodic_run import PhaseAverage, mean_statistics, run_periodic

from .test_section import PERIOD, hover_wing, tiny_model

PHI = np.arange(256) / 256
SIGMA = np.array([0.2, 0.2, 0.0126])  # per-cycle noise of F'_x, F'_y, M'
MEAN = np.array([1.0, 2.0, 0.05])     # exact cycle means of the signal on the 256 phases


def signal(phase):
    """Periodic part: F' = (1 + ½cos 2πφ) + i(2 + sin 2πφ + 0.3 cos 4πφ), M' = 0.05 + 0.2 sin."""
    s = 2 * np.pi * phase
    force = (1 + 0.5 * np.cos(s)) + 1j * (2 + np.sin(s) + 0.3 * np.cos(2 * s))
    return force, 0.05 + 0.2 * np.sin(s)


def offsets(rho, seed, n=400):
    """(n, 3) per-cycle offsets, stationary AR(1) with lag-1 correlation rho, std SIGMA."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((n, 3))
    x = np.empty((n, 3))
    x[0] = e[0]
    for k in range(1, n):
        x[k] = rho * x[k - 1] + math.sqrt(1 - rho**2) * e[k]
    return x * SIGMA


class StandIn:
    """Replaces ``simulate``: one call is one cycle; records the start times asked for."""

    def __init__(self, table, fail_at=None):
        self.table, self.fail_at, self.calls = table, fail_at, []

    def __call__(self, grid, motion, nu, t_end, *, t0=0.0, moment_point=0j, options=None,
                 initial=None, callback=None, step=None):
        period = t_end - t0
        k = round(t0 / period)
        if k == self.fail_at:
            raise KeyboardInterrupt  # the run is interrupted during cycle k
        assert (initial is None) == (k == 0)  # resumed from the stored state
        assert initial is None or initial.t == pytest.approx(t0)
        self.calls.append(k)
        t = t0 + period * np.linspace(0, 1, 513)
        force, moment = signal((t - t0) / period)
        a = self.table[k]
        return cfd.FlowResult(t=t, force=force + a[0] + 1j * a[1], moment=moment + a[2],
                              angle=0 * t, grid=grid, nu=nu, moment_point=moment_point,
                              final=cfd.initial_state(grid, motion, t0=t_end), steps=k + 1)


@pytest.fixture(scope="module")
def run():
    return tiny_model(None).section_run(hover_wing(), np.zeros((64, 3)))


@pytest.fixture
def stand_in(monkeypatch):
    def install(table, fail_at=None):
        fake = StandIn(table, fail_at)
        monkeypatch.setattr(_periodic_run, "simulate", fake)
        return fake
    return install


def by_hand(means):
    """Independent ε (3,) of per-cycle means (N, 3): AR(1)-inflated standard error over S."""
    n = means.shape[0]
    d = means - means.mean(axis=0)
    s = np.std(means, axis=0, ddof=1)
    rho = np.array([min(0.9, np.dot(d[1:, i], d[:-1, i]) / np.dot(d[:, i], d[:, i]))
                    for i in range(3)])
    r = np.clip(rho, 0.0, None)
    f = np.sqrt((1 + r) / (1 - r))  # 1 for ρ ≤ 0
    f_bar, m_bar = signal(PHI)
    f_bar = f_bar + means[:, 0].mean() - MEAN[0] + 1j * (means[:, 1].mean() - MEAN[1])
    m_bar = m_bar + means[:, 2].mean() - MEAN[2]
    size = np.sqrt([np.mean(np.abs(f_bar) ** 2)] * 2 + [np.mean(m_bar**2)])
    return f * s / math.sqrt(n) / size, rho


# -- (a) i.i.d. noise: phase average, σ/√N, first N that passes ------------------------------
def test_iid_noise_average_and_standard_error(run, stand_in):
    table = offsets(0.0, seed=7)
    fake = stand_in(table)
    avg = PhaseAverage(transient=3, mean_tol=0.015, min_cycles=8)
    out = run_periodic(run, max_cycles=200, average=avg)
    n = out.averaged
    assert out.cycles == 3 + n and fake.calls == list(range(3 + n))
    assert len(out.changes) == out.cycles - 1
    kept = table[3:3 + n]
    np.testing.assert_allclose(out.cycle_means, MEAN + kept, atol=1e-12)
    # The phase average is the signal plus the mean offset, closed at φ = 1.
    force, moment = signal(PHI)
    np.testing.assert_allclose(out.cycle.force[:-1],
                               force + kept[:, 0].mean() + 1j * kept[:, 1].mean(), atol=1e-12)
    np.testing.assert_allclose(out.cycle.moment[:-1], moment + kept[:, 2].mean(), atol=1e-12)
    assert out.cycle.force[-1] == out.cycle.force[0] and out.cycle.phase[-1] == 1.0
    # Its error is the mean of N offsets: within 3 σ/√N of zero.
    assert np.all(np.abs(kept.mean(axis=0)) < 3 * SIGMA / math.sqrt(n))
    # Standard error against the analytic σ/√N (sampling tolerance of s and ρ at N of ~30).
    eps, _ = by_hand(out.cycle_means)
    np.testing.assert_allclose(out.stderr, eps, rtol=1e-10)
    size = out.stderr * math.sqrt(n) / SIGMA  # = f (s/σ) / S: S from the signal
    f_bar, m_bar = signal(PHI)
    ratio = size * np.sqrt([np.mean(np.abs(f_bar) ** 2)] * 2 + [np.mean(m_bar**2)])
    assert np.all((ratio > 0.6) & (ratio < 1.6)), ratio
    # It stopped at the first N >= min_cycles where max ε < mean_tol.
    assert np.max(eps) < 0.015
    for m in range(8, n):
        assert np.max(by_hand(MEAN + table[3:3 + m])[0]) >= 0.015, m
    assert 15 < n < 60


def test_standard_error_is_honest_for_iid_and_ar1():
    """Monte Carlo over 2000 sequences: ε against the exact standard error of the mean.

    AR(1): Var(mean) = σ²/N (1 + 2 Σ_{k<N} (1 − k/N) ρ^k); without the factor √((1+ρ)/(1−ρ))
    the standard error would be half of it at ρ = 0.6. The estimate of ρ is biased low by
    about (1 + 4ρ)/N, so ε is a few per cent low for AR(1) and a few per cent high (the
    positive estimates of ρ = 0) for i.i.d. sequences; 95 % intervals cover 92–95 %.
    """
    rng = np.random.default_rng(3)
    reps = 2000
    for n, rho in ((40, 0.0), (100, 0.6)):
        x = np.empty((reps, n))
        x[:, 0] = rng.standard_normal(reps)
        e = rng.standard_normal((reps, n))
        for k in range(1, n):
            x[:, k] = rho * x[:, k - 1] + math.sqrt(1 - rho**2) * e[:, k]
        exact = (1 + 2 * sum((1 - k / n) * rho**k for k in range(1, n))) / n
        stats = [mean_statistics(seq[:, None]) for seq in x]
        se = np.array([st[0][0] for st in stats])
        drift = np.array([st[1][0] for st in stats])
        assert 0.85 < np.std(drift) < 1.3  # about N(0, 1) without a trend
        means = x.mean(axis=1)
        assert np.var(means) / exact == pytest.approx(1.0, abs=0.1)  # the sequences are right
        assert 0.9 < np.sqrt(np.mean(se**2) / exact) < 1.12
        assert 0.9 < np.mean(np.abs(means) < 1.96 * se) < 0.97
        plain = np.sqrt(np.mean(x.var(axis=1, ddof=1)) / n / exact)
        assert plain == pytest.approx(1.0, abs=0.05) if rho == 0 else plain < 0.6


# -- (b) AR(1) noise through the run -----------------------------------------------------------
def test_ar1_noise_inflates_the_standard_error(run, stand_in):
    table = offsets(0.7, seed=11)
    stand_in(table)
    out = run_periodic(run, max_cycles=300, average=PhaseAverage(transient=2, mean_tol=0.03))
    n = out.averaged
    eps, rho = by_hand(MEAN + table[2:2 + n])
    np.testing.assert_allclose(out.stderr, eps, rtol=1e-10)
    assert np.all(rho > 0.3)  # correlated cycles (ρ = 0.7, estimated from N of tens)
    plain = np.std(out.cycle_means, axis=0, ddof=1) / math.sqrt(n)
    f_bar, m_bar = out.cycle.force[:-1], out.cycle.moment[:-1]
    size = np.sqrt([np.mean(np.abs(f_bar) ** 2)] * 2 + [np.mean(m_bar**2)])
    factor = out.stderr * size / plain
    np.testing.assert_allclose(factor, np.sqrt((1 + rho) / (1 - rho)), rtol=1e-10)
    assert np.all(factor > 1.3)
    _, drift, rho_fn = mean_statistics(out.cycle_means)
    np.testing.assert_allclose(out.drift, drift)
    np.testing.assert_allclose(rho_fn, rho, rtol=1e-12)


def test_drift_of_a_trend():
    """A linear trend of 3 s over the window: drift (a²N/4 over the spread) well above 3."""
    rng = np.random.default_rng(5)
    n = 40
    values = (rng.standard_normal(n) + np.linspace(0, 3, n))[:, None]
    se, drift, _ = mean_statistics(values)
    assert drift[0] > 3
    flat = mean_statistics(rng.standard_normal((n, 1)))[1]
    assert abs(flat[0]) < 3
    const = mean_statistics(np.ones((5, 2)))
    np.testing.assert_array_equal(np.concatenate(const), 0.0)  # periodic: no error, no drift
    with pytest.raises(ValueError, match="N >= 2"):
        mean_statistics(np.ones((1, 3)))


# -- (c) not converged ---------------------------------------------------------------------------
def test_not_converged_raises_with_standard_errors(run, stand_in):
    table = offsets(0.0, seed=2)
    stand_in(table)
    avg = PhaseAverage(transient=2, mean_tol=1e-3, min_cycles=5)
    with pytest.raises(cfd.CFDError, match=r"after 9 cycles \(2 transient, 7 averaged\)") as err:
        run_periodic(run, max_cycles=9, average=avg)
    eps, _ = by_hand(MEAN + table[2:9])
    message = str(err.value)
    assert ", ".join(f"{e:.3g}" for e in eps) in message
    assert "> mean_tol = 0.001" in message and "raise max_cycles" in message
    with pytest.raises(ValueError, match="transient \\+ min_cycles = 7"):
        run_periodic(run, max_cycles=6, average=avg)
    for bad in ({"transient": -1}, {"min_cycles": 2}, {"mean_tol": 0.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            PhaseAverage(**bad)
    with pytest.raises(ValueError, match="max_cycles=2 < transient"):
        tiny_model(None, average=PhaseAverage())
    with pytest.raises(TypeError, match="PhaseAverage"):
        tiny_model(None, average=0.02)


# -- (d) resume and the shared flow history ----------------------------------------------------
def test_resume_gives_the_uninterrupted_result(run, stand_in, tmp_path):
    table = offsets(0.5, seed=4)
    avg = PhaseAverage(transient=3, mean_tol=0.015, min_cycles=6)
    stand_in(table)
    whole = run_periodic(run, max_cycles=200, average=avg)  # no cache, in one go
    total = whole.cycles
    assert total > 12
    # Interrupted during cycle 7, then stopped by max_cycles = 11, then run to the end.
    fake = stand_in(table, fail_at=7)
    with pytest.raises(KeyboardInterrupt):
        run_periodic(run, max_cycles=200, average=avg, cache_dir=tmp_path)
    assert fake.calls == list(range(7))
    fake = stand_in(table)
    with pytest.raises(cfd.CFDError, match="after 11 cycles"):
        run_periodic(run, max_cycles=11, average=avg, cache_dir=tmp_path)
    assert fake.calls == list(range(7, 11))  # only the missing cycles
    fake = stand_in(table)
    resumed = run_periodic(run, max_cycles=200, average=avg, cache_dir=tmp_path)
    assert fake.calls == list(range(11, total))
    assert (resumed.cycles, resumed.averaged) == (whole.cycles, whole.averaged)
    for name in ("changes", "stderr", "drift", "cycle_means", "cycle_force", "cycle_moment"):
        np.testing.assert_array_equal(getattr(resumed, name), getattr(whole, name))
    np.testing.assert_array_equal(resumed.cycle.force, whole.cycle.force)
    np.testing.assert_array_equal(resumed.cycle.moment, whole.cycle.moment)
    # More cycles stored than a looser tolerance needs: nothing run, its own first N.
    fake = stand_in(table)
    loose = run_periodic(run, max_cycles=200, average=PhaseAverage(3, 0.06, 6),
                         cache_dir=tmp_path)
    assert fake.calls == []
    stand_in(table)
    assert loose.cycles == run_periodic(run, max_cycles=200,
                                        average=PhaseAverage(3, 0.06, 6)).cycles < total


def test_periodic_and_averaged_runs_share_one_history(run, stand_in, tmp_path):
    table = offsets(0.0, seed=9)
    fake = stand_in(table)
    periodic = run_periodic(run, cycle_tol=1e9, max_cycles=5, cache_dir=tmp_path)
    assert periodic.cycles == 2 and fake.calls == [0, 1]
    assert periodic.averaged == 0 and np.all(np.isnan(periodic.stderr))
    force, _ = signal(periodic.cycle.phase)
    np.testing.assert_array_equal(periodic.cycle.force,  # the last cycle, as it came
                                  force + table[1, 0] + 1j * table[1, 1])
    avg = PhaseAverage(transient=1, mean_tol=0.05, min_cycles=4)
    fake = stand_in(table)
    averaged = run_periodic(run, max_cycles=100, average=avg, cache_dir=tmp_path)
    assert fake.calls == list(range(2, averaged.cycles))  # continues the periodic run
    stand_in(table)
    fresh = run_periodic(run, max_cycles=100, average=avg)
    np.testing.assert_array_equal(averaged.cycle_means, fresh.cycle_means)
    # An entry written before samples were kept: the periodic mode continues it, averaging
    # over cycles it has no samples of starts again from rest.
    cache = _cache.RunCache(tmp_path)
    key = run.key()
    entry = cache.load(key)
    old = {k: v for k, v in entry.items() if not k.startswith("samples.")}
    cache.store(key, old)
    fake = stand_in(table)
    with pytest.raises(cfd.CFDError, match="not periodic"):
        run_periodic(run, cycle_tol=1e-12, max_cycles=int(entry["cycles"]) + 1,
                     cache_dir=tmp_path)
    assert fake.calls == [int(entry["cycles"])]
    fake = stand_in(table)
    again = run_periodic(run, max_cycles=100, average=avg, cache_dir=tmp_path)
    assert fake.calls == list(range(again.cycles))
    np.testing.assert_array_equal(again.cycle_means, fresh.cycle_means)


# -- the adapter ------------------------------------------------------------------------------
def test_section_loads_of_a_phase_average(stand_in, tmp_path):
    """SectionLoads: averaged, ε, per-cycle body means; mean = mean of the cycle means."""
    table = offsets(0.0, seed=13)
    stand_in(table)
    wing = hover_wing()
    avg = PhaseAverage(transient=2, mean_tol=0.04, min_cycles=5)
    model = tiny_model(tmp_path, average=avg, max_cycles=100)
    t = PHI * PERIOD
    res = model.section_loads(wing, t, np.zeros((256, 4)))
    out = run_periodic(model.section_run(wing, np.zeros((64, 3))), max_cycles=100,
                       average=avg, cache_dir=tmp_path)  # from the cache
    assert res.averaged == out.averaged and res.cycles == out.cycles
    np.testing.assert_array_equal(res.stderr, out.stderr)
    assert res.cycle_means.shape == (res.averaged, 3)
    # Per-cycle body means, cycle by cycle through the adapter's own map.
    setup = model._setup(wing)
    geom, speed = setup.geometry, setup.speed
    for k in (0, res.averaged - 1):
        loads = model._body_loads(wing, geom, speed, PHI, out.cycle_force[k],
                                  out.cycle_moment[k])
        np.testing.assert_allclose(res.cycle_means[k], loads.mean(axis=0), rtol=1e-12,
                                   atol=1e-18)
    np.testing.assert_allclose(res.mean, res.cycle_means.mean(axis=0), rtol=1e-10, atol=1e-18)
    np.testing.assert_allclose(res.mean_stderr, mean_statistics(res.cycle_means)[0])
    assert np.all(res.mean_stderr > 0)
    with pytest.raises(ValueError):
        res.cycle_means[0, 0] = 1.0  # read-only
    assert "phase average of" in repr(res) and "average=PhaseAverage(" in repr(model)
    assert len(res.plot()) == 2
    periodic = tiny_model(tmp_path).section_loads(wing, t, np.zeros((256, 4)))
    assert periodic.averaged == 0 and periodic.cycle_means.shape == (0, 3)
    assert np.all(np.isnan(periodic.stderr)) and np.all(np.isnan(periodic.mean_stderr))
    assert "change" in repr(periodic)


def test_settings_reach_the_worker_runs(stand_in, tmp_path):
    """The derivative runs with ``average``: each of the seven runs is phase-averaged."""
    stand_in(offsets(0.0, seed=21))
    avg = PhaseAverage(transient=1, mean_tol=0.05, min_cycles=4)
    model = tiny_model(None, average=avg, max_cycles=100)
    assert model._settings("x")["average"] is avg
    with ThreadPoolExecutor(1) as pool:
        tab, cycles = model._tabulate(hover_wing(), np.arange(32) / 32, np.zeros((32, 3)),
                                      0.05, pool)
    assert np.all(np.array(cycles) >= 5)
    # The stand-in's loads do not depend on the body motion: zero derivatives, exactly.
    np.testing.assert_array_equal(tab.derivatives, 0.0)
