"""The wing equivalent plate against beam theory, Bredt-Batho torsion and hand masses.

A slender rectangular two-spar wing box (span 200 in, chord 20 in, depth 4 in, L/c = 10),
aluminium with nu = 0 so that plate and beam theory share the same modulus:

* bending: EI = 2 E t_s c (h/2)^2 + 4 E a_cap z_cap^2 + 2 E t_w h_w^3 / 12 (skins as
  membranes at the surface, caps at their centroids, webs), tip deflection under a tip
  force P: P L^3 / (3 EI) + P L / (G A_web) (Timoshenko beam) — within 1 %;
* torsion: Bredt-Batho single cell GJ = 4 A^2 G / (2 c / t_s + 2 h / t_w), twist rate
  measured between 0.5 L and 0.9 L (away from the root's warping restraint) — within 3 %;
* mass of skins, caps and webs against a hand sum — to 1e-9.
"""
import numpy as np
import pytest

from engine.design import Material
from engine.structures.laminate import constant_angle
from engine.structures.modes import mode_labels, mode_participation
from engine.structures.wing import Member, SkinLayer, SolidPlate, WingModel, WingSegment, thickness_coefficients

E = 10e6
AL0 = Material(E, E, E / 2, 0.0, E / 2, E / 2, 0.1)
L, C, H = 200.0, 20.0, 4.0
TS, TW, WC, TC = 0.1, 0.5, 1.0, 0.2


def box(order=8, ts=TS):
    corners = np.array([[0, 0], [C, 0], [C, L], [0, L]], float)
    seg = WingSegment(corners, lambda x, y: np.full_like(x, H / 2), lambda x, y: np.full_like(x, -H / 2))
    layers = [SkinLayer(s, AL0, constant_angle(90.0), (thickness_coefficients(ts, ts),))
              for s in ("upper", "lower")]
    members = [Member("spar", 0, v, WC, TC, TW, AL0) for v in (-1.0, 1.0)]
    return WingModel([seg], layers=layers, members=members, order=order)


def test_box_bending_against_timoshenko_beam():
    wm = box()
    zc = H / 2 - TC / 2
    EI = 2 * E * TS * C * (H / 2) ** 2 + 4 * E * WC * TC * zc ** 2 + 2 * E * TW * (H - 2 * TC) ** 3 / 12
    P = 100.0
    q = wm.solve(wm.point_forces([0.0, C], [L, L], [P / 2, P / 2]))
    w_tip = wm.fields_at(q, [C / 2], [L])["w"][0]
    w_ref = P * L ** 3 / (3 * EI) + P * L / (E / 2 * 2 * TW * (H - 2 * TC))
    assert w_tip == pytest.approx(w_ref, rel=0.01)


def test_box_torsion_against_bredt_batho():
    wm = box(order=10)
    T = 1000.0
    q = wm.solve(wm.point_forces([0.0, C], [L, L], [T / C, -T / C]))
    ys = np.array([0.5 * L, 0.9 * L])
    twist = (wm.fields_at(q, [0, 0], ys)["w"] - wm.fields_at(q, [C, C], ys)["w"]) / C
    rate = (twist[1] - twist[0]) / (ys[1] - ys[0])
    GJ = 4 * (C * H) ** 2 * (E / 2) / (2 * C / TS + 2 * H / TW)
    assert rate == pytest.approx(T / GJ, rel=0.03)


def test_mass_matrix_against_hand_mass():
    wm = box(order=6)
    rho = 0.1 / 386.088
    mass = rho * (2 * TS * C * L + 2 * 2 * WC * TC * L + 2 * TW * (H - 2 * TC) * L)
    q = np.zeros(wm.ndof)
    q[wm.dof_slice(0, 2).start] = 1.0  # w = P0 P0 = 1: rigid heave
    assert q @ wm.matrices.M @ q == pytest.approx(mass, rel=1e-9)


def test_solid_plate_mode_labels_and_convergence():
    """A slender solid cantilever plate: first bending, then second bending and first
    torsion in beam-theory order, labelled by shape; frequencies decrease with order."""
    corners = np.array([[0, 0], [10, 0], [10, 100], [0, 100]], float)
    seg = WingSegment(corners, lambda x, y: np.full_like(x, 0.1), lambda x, y: np.full_like(x, -0.1))
    al = Material(E, E, E / 2.6, 0.3, E / 2.6, E / 2.6, 0.1)
    prev = None
    for order in (6, 8, 10):
        wm = WingModel([seg], solid=SolidPlate(al, (thickness_coefficients(0.2, 0.2),)), order=order)
        lam, q = wm.modes(4)
        f = np.sqrt(lam) / (2 * np.pi)
        if prev is not None:
            assert np.all(f <= prev * (1 + 1e-9))
        prev = f
    labels = mode_labels([mode_participation(wm, q[:, j]) for j in range(4)])
    assert labels[0] == "1st bending" and labels[1] == "2nd bending"
    assert "1st torsion" in labels
    # Euler-Bernoulli first bending with E/(1 - nu^2) bounds the plate from above, E from below
    m = 0.1 / 386.088 * 10 * 0.2
    fb = 1.8751 ** 2 / (2 * np.pi) * np.sqrt(E * 10 * 0.2 ** 3 / 12 / (m * 100 ** 4))
    assert fb < f[0] < fb / np.sqrt(1 - 0.09)
