"""Wake sheets: Adams–Bashforth convection, core growth, far-wake drift, plate crossings."""

import math

import numpy as np
import pytest

from periodic_flight.cfd import vlm
from periodic_flight.cfd.vlm._sheets import Sheet
from periodic_flight.cfd.vlm._solver import LAMB_OSEEN
from periodic_flight.cfd.vlm._wake import far_wake_velocity, inflow, penetration


def _edge(x=0.0):
    return np.array([[[x, 0.0, 0.0], [x, 1.0, 0.0]]])      # one wing, 2 vertices, 1 ring


def test_adams_bashforth_is_exact_for_a_linear_velocity():
    # u(t) = a t at every vertex: AB2 with unequal steps integrates it exactly (x = a t²/2);
    # explicit Euler lags by a Σ Δt²/2
    a = np.array([1.0, 0.0, 0.5])
    times = np.cumsum([0.0, 0.1, 0.25, 0.15, 0.3])
    sheet = Sheet.empty(_edge(), 0.0)
    euler = Sheet.empty(_edge(), 0.0)
    for t0, t1 in zip(times[:-1], times[1:]):
        sheet = sheet.shed(sheet.moved(np.broadcast_to(a * t0, sheet.vertices.shape).copy(),
                                       t1 - t0), np.broadcast_to(a * t0, sheet.vertices.shape),
                           t1 - t0, _edge(), t1, None)
        v = np.broadcast_to(a * t0, euler.vertices.shape).copy()
        euler = euler.shed(euler.moved(v, t1 - t0, "euler"), v, t1 - t0, _edge(), t1, None)
    # the oldest row left the edge at t = 0; its first move is Euler (short by a Δt₁²/2),
    # every later one exact
    exact = a * times[-1] ** 2 / 2 - a * times[1] ** 2 / 2
    np.testing.assert_allclose(sheet.vertices[0, -1, 0], exact, atol=1e-14)
    assert not np.allclose(euler.vertices[0, -1, 0], exact, atol=1e-3)


def test_core_growth_is_lamb_oseen():
    sheet = Sheet(vertices=np.zeros((1, 3, 2, 3)), gamma=np.zeros((1, 2, 1)),
                  birth=np.array([2.0, 1.5, 1.0]))
    nu, r0 = 1.5e-5, 1e-4
    np.testing.assert_allclose(sheet.core2(2.0, r0, 4 * LAMB_OSEEN * nu),
                               r0**2 + 4 * 1.25643 * nu * np.array([0.0, 0.5, 1.0]))


def test_far_rows_descend_rigidly_with_the_actuator_disk_inflow():
    lat = vlm.rectangular_lattice(1.0, 0.3, n_chord=2, n_span=2)
    problem = vlm.VLMProblem(lat, core=0.01, density=1.2, free_wake_rows=1, disk_area=0.5)
    force = np.array([0.0, 0.0, -0.3])                # upwards on the wings: the jet goes down
    v_i = inflow(problem, force)
    np.testing.assert_allclose(v_i, [0.0, 0.0, math.sqrt(0.3 / (2 * 1.2 * 0.5))])
    # on the disk's axis: v_i at the disk (and above it), 2 v_i far below, v_i (1 + 1/√2) at
    # one disk radius √(A/π) down (the semi-infinite vortex cylinder)
    radius = math.sqrt(0.5 / math.pi)
    z = np.array([-1.0, 0.0, radius, 1e6])
    v = far_wake_velocity(problem, v_i, np.column_stack([0 * z, 0 * z, z]), np.zeros(3))
    np.testing.assert_allclose(v[:, 2] / v_i[2], [1.0, 1.0, 1 + 1 / math.sqrt(2), 2.0],
                               rtol=1e-9)
    sheet = Sheet.empty(_edge(), 0.0)
    rng = np.random.default_rng(0)
    for k in range(4):
        v = rng.standard_normal((1, sheet.free_rows(1), 2, 3))
        far = np.full((1, sheet.vertices.shape[1] - v.shape[1], 3), 0.5)
        sheet = sheet.shed(sheet.moved(v, 0.1, far=far), v, 0.1, _edge(), 0.1 * (k + 1),
                           None)
    # rows 2 … 4 are far: each keeps its shape and moves by its velocity x Δt
    v = rng.standard_normal((1, 2, 2, 3))
    far = rng.standard_normal((1, 3, 3))
    moved = sheet.moved(v, 0.1, far=far)
    np.testing.assert_allclose(moved[0, 2:], sheet.vertices[0, 2:] + 0.1 * far[0, :, None])


def test_wake_rings_crossing_the_plate_lose_their_circulation():
    # a wake vertex whose path goes through the plate (inside the planform) takes the
    # circulation of its rings away; one that passes beside the plate does not
    lat = vlm.rectangular_lattice(1.0, 0.4, n_chord=2, n_span=2)
    problem = vlm.VLMProblem(lat, core=0.01, penetration="remove")
    frames = vlm.translation(np.array([0.0, 1.0]), 0.0, 0.0)
    f0 = frames.at(0)
    # wing axes: x span (0 … 1), y normal, z chord (0 … 0.4); vertices 3 rows x 2 columns
    p = np.zeros((1, 3, 2, 3))
    p[0, :, 0] = [[0.0, 0.0, 0.4], [0.5, 0.1, 0.2], [0.5, 0.1, 0.8]]
    p[0, :, 1] = [[1.0, 0.0, 0.4], [0.8, 0.1, 0.9], [0.8, 0.1, 1.2]]
    to_inertial = f0.origin[:, None, None, :] + np.einsum("wij,wkcj->wkci", f0.rotation, p)
    q = p.copy()
    q[0, 1, 0, 1] = -0.1     # crosses at (0.5, 0.2): on the plate
    q[0, 2, 1, 1] = -0.1     # crosses at (0.8, 1.2): behind the trailing edge
    new = f0.origin[:, None, None, :] + np.einsum("wij,wkcj->wkci", f0.rotation, q)
    sheet = Sheet(vertices=to_inertial, gamma=np.array([[[1.0], [2.0]]]),
                  birth=np.array([0.0, -1.0, -2.0]))
    moved, gamma, count = penetration(problem, f0, f0, sheet, new)
    assert count == 1
    np.testing.assert_array_equal(gamma, [[[0.0], [0.0]]])
    np.testing.assert_array_equal(moved, new)
    push = vlm.VLMProblem(lat, core=0.01, penetration="push")
    moved, gamma, _ = penetration(push, f0, f0, sheet, new)
    back = np.einsum("wji,wkcj->wkci", f0.rotation, moved - f0.origin[:, None, None, :])
    np.testing.assert_allclose(back[0, 1, 0], [0.5, 0.01, 0.2], atol=1e-12)
    np.testing.assert_array_equal(gamma, sheet.gamma)


def test_shed_row_is_placed_a_fraction_of_the_step_behind_the_edge():
    # the old edge row, carried by the flow from e_k to e_k + Δt u, is put at
    # e_{k+1} + f (e_k + Δt u − e_{k+1}) (the lumped-vortex rule, f = ¼); its next move is
    # Euler's (it was placed, not carried), every older row's Adams–Bashforth
    u, dt = np.array([1.0, 0.0, 0.0]), 0.1
    sheet = Sheet.empty(_edge(0.0), 0.0)
    v = np.broadcast_to(u, sheet.vertices.shape).copy()
    sheet = sheet.shed(sheet.moved(v, dt), v, dt, _edge(-0.2), dt, None, fraction=0.25)
    # edge moved to x = −0.2, the flow took the old row to +0.1: placed at −0.2 + ¼ 0.3
    np.testing.assert_allclose(sheet.vertices[0, 1, :, 0], -0.125, atol=1e-15)
    np.testing.assert_allclose(sheet.vertices[0, 0, :, 0], -0.2, atol=1e-15)
    v = np.broadcast_to(2 * u, sheet.vertices.shape).copy()
    moved = sheet.moved(v, dt)
    np.testing.assert_allclose(moved[0, 1, :, 0], -0.125 + 2 * dt, atol=1e-15)
    with pytest.raises(ValueError, match="shed_fraction"):
        vlm.VLMProblem(vlm.rectangular_lattice(1.0, 0.3, n_chord=2, n_span=2), core=0.01,
                       shed_fraction=0.0)


def test_last_ring_closes_on_the_trailing_edge():
    # ring rows a quarter panel aft of the panels, the last one's trailing side on the edge;
    # tangency at the panels' three-quarter-chord points, for either chordwise spacing
    for spacing in ("uniform", "cosine"):
        lat = vlm.rectangular_lattice(1.0, 0.4, n_chord=4, n_span=3, chord_spacing=spacing)
        p, q = lat.panels, lat.rings
        np.testing.assert_allclose(q[-1], p[-1], atol=1e-15)
        np.testing.assert_allclose(q[:-1], p[:-1] + 0.25 * (p[1:] - p[:-1]), atol=1e-15)
        z = lat.collocation[:, 0, 2]
        np.testing.assert_allclose(z, p[:-1, 0, 2] + 0.75 * np.diff(p[:, 0, 2]), atol=1e-15)
    z = vlm.rectangular_lattice(1.0, 1.0, n_chord=4, n_span=2, chord_spacing="cosine").panels
    np.testing.assert_allclose(z[:, 0, 2], 0.5 * (1 - np.cos(np.pi * np.arange(5) / 4)))
    with pytest.raises(ValueError, match="chord_spacing"):
        vlm.rectangular_lattice(1.0, 0.4, n_chord=4, n_span=3, chord_spacing="log")
