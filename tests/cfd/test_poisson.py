import numpy as np
import pytest

from periodic_flight.cfd import circle_grid, ellipse_grid, make_poisson


def _gaussian_case(g, z0=0.9 + 0.4j, s=0.35):
    """ψ = exp(−|z−z0|²/s²) and ω = −∇²ψ = −(4r²/s⁴ − 4/s²) ψ (Cartesian)."""
    r2 = np.abs(g.z - z0) ** 2
    psi = np.exp(-r2 / s**2)
    omega = -(4 * r2 / s**4 - 4 / s**2) * psi
    return psi, omega


@pytest.mark.parametrize(
    "make",
    [
        lambda n: circle_grid(n_mu=n, n_theta=n, far_field=15),
        lambda n: ellipse_grid(n_mu=n, n_theta=n, thickness=0.2, far_field=15),
    ],
)
def test_poisson_second_order(make):
    errors, sizes = [], [32, 64, 128]
    for n in sizes:
        g = make(n)
        psi_exact, omega = _gaussian_case(g)
        psi, c = make_poisson(g)(omega, psi_exact[0] - psi_exact[0].mean())
        errors.append(np.abs(psi - psi_exact).max())
        assert psi[0] == pytest.approx(psi_exact[0] - psi_exact[0].mean() + c)
    slope = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    assert -2.3 < slope < -1.7
    assert errors[-1] < 5e-3


def test_far_field_slope_gives_a_point_vortex():
    # zero vorticity, zero wall data, circulation Γ around the outer boundary: ψ = −Γ/(2π) ln r + c
    g = circle_grid(n_mu=40, n_theta=16, far_field=20)
    gamma = 1.3
    psi, c = make_poisson(g)(np.zeros(g.shape), np.zeros(g.n_theta), -gamma / (2 * np.pi))
    r = np.abs(g.z)
    expected = -gamma / (2 * np.pi) * np.log(r / r[-1])
    np.testing.assert_allclose(psi, expected, atol=1e-12)
    assert c == pytest.approx(expected[0, 0])


def test_dipole_is_exact_for_harmonic_data():
    # wall data sin θ, no vorticity: ψ = R sin θ / r for the circle (to O(Δ²))
    g = circle_grid(n_mu=64, n_theta=32, far_field=20)
    psi, c = make_poisson(g)(np.zeros(g.shape), 0.5 * np.sin(g.theta))
    r = np.abs(g.z)
    exact = 0.25 * np.sin(g.theta)[None, :] / r
    assert abs(c) < 1e-12
    assert np.abs(psi - exact).max() < 5e-3


def _dense(sub, diag, sup, cyclic=False):
    a = np.diag(diag) + np.diag(sub[1:], -1) + np.diag(sup[:-1], 1)
    if cyclic:
        a[0, -1], a[-1, 0] = sub[0], sup[-1]
    return a


@pytest.mark.parametrize("symmetric", [True, False])
def test_batched_tridiagonal_solves_match_dense_solves(symmetric):
    # the symmetrised L D L^T path (equal coefficients left and right, as the ADI lines) and
    # the pivoted LU fallback (unequal ones) against numpy's dense solver
    from periodic_flight.cfd._solver._tridiagonal import (
        factor_cyclic,
        factor_lines,
        solve_cyclic,
        solve_lines,
    )

    rng = np.random.default_rng(3)
    lines, n = 4, 11
    b = 0.1 + rng.random((lines, n))
    if symmetric:
        sub, diag, sup = -b, 1.0 + 2.0 * b, -b
    else:
        sub, diag, sup = -b, 2.5 + rng.random((lines, n)), -rng.random((lines, n))
    rhs = rng.standard_normal((lines, n))
    fac = factor_lines(sub, diag, sup)
    assert fac[0] == ("pt" if symmetric else "gt")
    x = solve_lines(fac, rhs)
    xc = solve_cyclic(factor_cyclic(sub, diag, sup), rhs)
    for k in range(lines):
        ref = np.linalg.solve(_dense(sub[k], diag[k], sup[k]), rhs[k])
        ref_c = np.linalg.solve(_dense(sub[k], diag[k], sup[k], cyclic=True), rhs[k])
        np.testing.assert_allclose(x[k], ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(xc[k], ref_c, rtol=1e-12, atol=1e-12)
