"""Planforms (segments, cranks, design-file form) and substructure (spars, ribs, webs,
caps, skin panels).

Hand references: a trapezoid of semispan s, chords c_r, c_t = l c_r has
S = s (c_r + c_t)/2, MAC = (2/3) c_r (1 + l + l^2)/(1 + l) at y = (s/3)(1 + 2 l)/(1 + l),
full-wing aspect ratio (2 s)^2 / (2 S).
"""
import math
from pathlib import Path

import numpy as np
import pytest

from engine.geometry import (
    NACA4,
    Member,
    Planform,
    Ribs,
    Segment,
    Spars,
    business_jet,
    business_jet_substructure,
    cap_offsets,
    henson_swept,
    henson_uniform,
    rib_lines,
    skin_panels,
    spar_lines,
    spar_x,
    web_extent,
    web_height,
)

AIRFOILS = Path(__file__).resolve().parents[1] / "data" / "airfoils"


def shoelace(c):
    x, y = np.asarray(c)[:, 0], np.asarray(c)[:, 1]
    return 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def cranked():
    return Planform.from_dict({"segments": [
        {"span": 100, "root_chord": 90, "tip_chord": 60, "sweep_le_deg": 30,
         "twist_deg": [2, 0], "airfoils": {"root": "NACA2415", "tip": "NACA2412"}},
        {"span": 92, "tip_chord": 35, "sweep_le_deg": 20, "twist_deg": [None, -2],
         "airfoils": {"tip": "NACA0010"}}]})


# -- planform -------------------------------------------------------------------------

def test_uniform_wing_area_mac_aspect_ratio_by_hand():
    p = henson_uniform()
    s, cr, ct = 192.0, 72.0, 35.0
    lam = ct / cr
    assert p.semispan == s and p.root_chord == cr and p.tip_chord == ct
    assert p.area == pytest.approx(s * (cr + ct) / 2)                     # 10272 in^2
    assert p.mac == pytest.approx(2 / 3 * cr * (1 + lam + lam ** 2) / (1 + lam))
    assert p.y_mac == pytest.approx(s / 3 * (1 + 2 * lam) / (1 + lam))
    assert float(p.chord(p.y_mac)) == pytest.approx(p.mac)                # MAC = c(y_mac)
    assert p.aspect_ratio == pytest.approx((2 * s) ** 2 / (2 * p.area))   # 7.178
    assert p.taper == pytest.approx(lam)
    # Table 4-1's 5.5 deg = the LE sweep of the trapezoid with an unswept mid-chord line
    assert p.sweep_le[0] == pytest.approx(5.5, abs=0.01)
    assert p.sweep(0.5)[0] == pytest.approx(0.0, abs=1e-12)
    assert henson_uniform(sweep_le_deg=0).sweep_le[0] == 0.0
    np.testing.assert_allclose(p.tc([0, 100, 192]), 0.0833)
    np.testing.assert_allclose(p.depth(50.0, [0.0, 0.5, 1.0]), 0.0833 * float(p.chord(50.0)))


def test_swept_and_business_jet_planforms():
    p = henson_swept()
    assert p.sweep_le[0] == pytest.approx(30.0)
    assert float(p.x_le(192)) == pytest.approx(192 * math.tan(math.radians(30)))
    np.testing.assert_allclose(p.tc([0, 96, 192]), [0.15, 0.105, 0.06], atol=1e-3)
    bj = business_jet()
    assert bj.semispan == 240 and bj.root_chord == 72 and bj.tip_chord == 27
    np.testing.assert_allclose(bj.tc([0, 240]), [0.08, 0.06], atol=1e-3)
    assert bj.airfoil(0).max_camber == pytest.approx(0.02, abs=1e-6)
    assert bj.airfoil(240).max_camber == pytest.approx(0.01, abs=1e-6)
    assert bj.airfoil(120).max_camber == pytest.approx(0.015, abs=1e-6)


def test_vectorised_spanwise_functions_and_range():
    p = henson_swept()
    y = np.array([[0.0, 48.0], [96.0, 192.0]])
    np.testing.assert_allclose(p.chord(y), 72 + (35 - 72) * y / 192)
    np.testing.assert_allclose(p.x_te(y), p.x_le(y) + p.chord(y))
    assert p.depth(y, 0.3).shape == (2, 2)
    with pytest.raises(ValueError, match="semispan"):
        p.chord(200.0)


def test_segment_corners_are_counter_clockwise():
    for p in (henson_uniform(), henson_swept(), business_jet(), cranked()):
        for seg, c in zip(p.segments, p.corners()):
            assert c.shape == (4, 2)
            assert shoelace(c) == pytest.approx(seg.area)                 # CCW => positive
            np.testing.assert_allclose(c[0], [seg.x_le_root, seg.y_root])   # root LE first
            np.testing.assert_allclose(c[1], [seg.x_le_root + seg.chord_root, seg.y_root])
            np.testing.assert_allclose(c[3], [seg.x_le_tip, seg.y_tip])
        assert shoelace(p.outline()) == pytest.approx(p.area)


def test_cranked_planform_is_continuous():
    p = cranked()
    assert len(p.segments) == 2 and p.semispan == 192
    a, b = p.segments
    assert a.y_tip == b.y_root and a.x_le_tip == b.x_le_root and a.chord_tip == b.chord_root == 60
    assert b.twist_root == 0 and b.twist_tip == -2
    assert b.airfoil_root is a.airfoil_tip                  # continues the previous tip section
    eps = 1e-9
    for f in (p.chord, p.x_le, p.x_te, p.twist):
        assert float(f(100 - eps)) == pytest.approx(float(f(100 + eps)), abs=1e-6)
    assert p.area == pytest.approx(100 * (90 + 60) / 2 + 92 * (60 + 35) / 2)
    assert p.mac == pytest.approx((a.int_c2 + b.int_c2) / p.area)
    assert p.sweep_le == pytest.approx([30, 20])
    # the section at the crank is NACA 2412 from both sides
    assert float(p.tc(100.0)) == pytest.approx(0.12, abs=1e-3)
    # design-file round trip (canonical form is stable)
    d = p.to_dict()
    assert "segments" in d and Planform.from_dict(d).to_dict() == d


def test_gaps_raise():
    s1 = Segment(0, 100, 0, 50, 90, 60)
    with pytest.raises(ValueError, match="not contiguous.*leading-edge x"):
        Planform.from_segments([s1, Segment(100, 192, 51, 80, 60, 35)])
    with pytest.raises(ValueError, match="not contiguous.*y"):
        Planform.from_segments([s1, Segment(101, 192, 50, 80, 60, 35)])
    with pytest.raises(ValueError, match="not contiguous.*chord"):
        Planform.from_segments([s1, Segment(100, 192, 50, 80, 59, 35)])
    with pytest.raises(ValueError, match="root_chord.*contiguous"):
        Planform.from_dict({"segments": [{"span": 100, "root_chord": 90, "tip_chord": 60},
                                         {"span": 92, "root_chord": 61, "tip_chord": 35}]})
    with pytest.raises(ValueError, match="y = 0"):
        Planform.from_segments([Segment(5, 100, 0, 50, 90, 60)])


def test_simple_dict_round_trip_and_keys():
    d = {"semispan": 192, "root_chord": 72, "tip_chord": 35, "sweep_le_deg": 0,
         "twist_deg": [0, 0], "airfoils": {"root": "NACA0015", "tip": "NACA0006"}}
    p = Planform.from_dict(d)
    assert p.to_dict() == {**d, "semispan": 192.0, "root_chord": 72.0, "tip_chord": 35.0,
                           "sweep_le_deg": 0.0, "twist_deg": [0.0, 0.0]}
    # taper, quarter-chord sweep, one airfoil, t/c scaling, a file airfoil
    q = Planform.from_dict({"semispan": 100, "root_chord": 40, "taper": 0.5, "sweep_c4_deg": 25,
                            "airfoil": {"file": "naca2412.dat"}, "tc": [0.14, 0.10]},
                           base_dir=AIRFOILS)
    assert q.tip_chord == 20 and q.sweep(0.25)[0] == pytest.approx(25)
    np.testing.assert_allclose(q.tc([0, 100]), [0.14, 0.10])
    r = Planform.from_dict(q.to_dict(), base_dir=AIRFOILS)
    assert r.to_dict() == q.to_dict()
    for bad in ({"root_chord": 72}, {"semispan": 10, "root_chord": -1},
                {"semispan": 10, "root_chord": 5, "sweep_deg": 3},
                {"semispan": 10, "root_chord": 5, "airfoils": {"root": "NACA9"}}):
        with pytest.raises(ValueError):
            Planform.from_dict(bad)


def test_twist_is_about_the_quarter_chord():
    p = Planform.simple(100, 40, 20, 10, twist_root=5, twist_tip=5, root_airfoil="NACA0012")
    y = 50.0
    c, xle = float(p.chord(y)), float(p.x_le(y))
    x, z = p.section_points(y, np.array([0.0, 0.25, 1.0]))
    assert x[1] == pytest.approx(xle + 0.25 * c) and z[1] == pytest.approx(0.0)   # axis fixed
    assert z[0] == pytest.approx(0.25 * c * math.sin(math.radians(5)))           # nose up
    assert z[2] == pytest.approx(-0.75 * c * math.sin(math.radians(5)))
    x0, z0 = p.section_points(y, 0.6, twist=False)
    assert x0 == pytest.approx(xle + 0.6 * c) and z0 == pytest.approx(0.0)


# -- substructure -----------------------------------------------------------------------

def test_spar_and_rib_defaults_match_table_6_1():
    spars, ribs = business_jet_substructure()
    # "equal chord and span fractions": k/9, which the table prints truncated to 2 decimals
    np.testing.assert_allclose(spars.positions, np.arange(1, 9) / 9)
    np.testing.assert_allclose(spars.positions, [0.11, 0.22, 0.33, 0.44, 0.55, 0.66, 0.77, 0.88], atol=0.009)
    np.testing.assert_allclose(ribs.positions, [0, .11, .22, .33, .44, .55, .66, .77, .88, 1.0], atol=0.009)
    assert spars.member == Member(2.0, 0.2, 0.2)                                     # Table 2-1
    np.testing.assert_allclose(Spars(3, front=0.15, rear=0.75).positions, [0.15, 0.45, 0.75])
    np.testing.assert_allclose(Ribs(3, include_ends=False).positions, [0.25, 0.5, 0.75])
    with pytest.raises(ValueError):
        Spars(2, positions=[0.6, 0.3])
    with pytest.raises(ValueError):
        Spars(2, positions=[0.3])
    # design-file form (nested cap/web, as engine.design.wing), flat keys accepted too
    d = Spars(2, positions=[0.2, 0.7]).to_dict()
    assert d["cap"] == {"width": 2.0, "thickness": 0.2} and d["web"] == {"thickness": 0.2}
    assert Spars.from_dict(d).positions == (0.2, 0.7)
    assert Ribs.from_dict({"count": 4, "cap_width": 1.5}).member.cap_width == 1.5


def test_spar_line_positions():
    p = cranked()
    spars = Spars(2, positions=[0.2, 0.65])
    lines = spar_lines(p, spars)
    assert len(lines) == 2
    for f, ln in zip(spars.positions, lines):
        np.testing.assert_allclose(ln[:, 1], [0, 100, 192])                   # through the crank
        np.testing.assert_allclose(ln[:, 0], p.x_le(ln[:, 1]) + f * p.chord(ln[:, 1]))
    # root: x = 0.2 * 90 = 18; crank: x_le = 100 tan 30 + 0.2 * 60
    assert lines[0][0, 0] == pytest.approx(18.0)
    assert lines[0][1, 0] == pytest.approx(100 * math.tan(math.radians(30)) + 12.0)
    y = np.linspace(0, 192, 7)
    np.testing.assert_allclose(spar_x(p, 0.65, y), p.x_le(y) + 0.65 * p.chord(y))
    ribs = rib_lines(p, Ribs(3))
    np.testing.assert_allclose([r[0, 1] for r in ribs], [0, 96, 192])
    np.testing.assert_allclose(ribs[1][:, 0], [p.x_le(96), p.x_te(96)])


def test_web_height_from_naca_thickness_at_the_spar():
    p = henson_swept()                       # NACA 0015 -> 0006, symmetric
    f, y = 0.3, 96.0
    c = 72 + (35 - 72) * 0.5                 # 53.5 in
    # 2 yt at x = 0.3 for t = 0.105 (the blended law, linear in t)
    x = 0.3
    yt = 5 * 0.105 * (0.2969 * math.sqrt(x) - 0.1260 * x - 0.3516 * x ** 2 + 0.2843 * x ** 3 - 0.1015 * x ** 4)
    assert float(web_height(p, f, y)) == pytest.approx(2 * yt * c, rel=1e-9)
    # a spar over the span and a rib over the chord, vectorised
    ys = np.linspace(0, 192, 5)
    eta = ys / 192
    law = (1 - eta) * NACA4("0015").thickness(0.3) + eta * NACA4("0006").thickness(0.3)
    np.testing.assert_allclose(web_height(p, 0.3, ys), law * p.chord(ys), rtol=1e-12)
    assert web_height(p, np.array([0.1, 0.5, 0.9]), 0.0).shape == (3,)
    # caps inside the surfaces (eq. 31), webs between the caps (eq. 32)
    m = Member(2.0, 0.2, 0.2)
    zu, zl = cap_offsets(p, f, y, m)
    assert float(zu) == pytest.approx(yt * c - 0.1) and float(zl) == pytest.approx(-yt * c + 0.1)
    zu2, _ = cap_offsets(p, f, y, m, t_skin_upper=0.05)
    assert float(zu2) == pytest.approx(yt * c - 0.15)
    zb, zt = web_extent(p, f, y, m)
    assert float(zt - zb) == pytest.approx(2 * yt * c - 0.4)
    # cambered: depth = (upper - lower) * chord of the blended section
    bj = business_jet()
    a = bj.airfoil(60.0)
    assert float(web_height(bj, 0.4, 60.0)) == pytest.approx(float((a.upper(0.4) - a.lower(0.4)) * bj.chord(60.0)))
    assert float(bj.surface_z(60.0, 0.4, "camber")) == pytest.approx(float(a.camber(0.4) * bj.chord(60.0)))


@pytest.mark.parametrize("make", [henson_swept, cranked, business_jet])
def test_skin_panel_area_is_conserved(make):
    p = make()
    spars, ribs = (Spars(5), Ribs(10)) if make is not business_jet else business_jet_substructure()
    panels = skin_panels(p, spars, ribs)
    f0, f1 = spars.positions[0], spars.positions[-1]
    # chord-fraction strip between the front and rear spar: (f1 - f0) S exactly
    assert sum(q.area for q in panels) == pytest.approx((f1 - f0) * p.area, rel=1e-12)
    for q in panels:
        assert q.corners.shape == (4, 2) and q.area > 0                          # CCW
    n_bays = (spars.count - 1) * (len(set(ribs.positions) | {0.0, 1.0}) - 1)
    n_extra = sum(1 for yb in p.breaks[1:-1] if not np.any(np.isclose(yb, ribs.fractions * p.semispan)))
    assert len(panels) == n_bays + n_extra * (spars.count - 1)
    full = skin_panels(p, spars, ribs, include_le=True, include_te=True)
    assert sum(q.area for q in full) == pytest.approx(p.area, rel=1e-12)
    assert {q.i for q in full} == set(range(spars.count + 1))


def test_skin_panels_indices_and_crank_split():
    p = cranked()                            # crank at y = 100, ribs at 0, 64, 128, 192
    panels = skin_panels(p, Spars(2, positions=[0.2, 0.7]), Ribs(4))
    assert len(panels) == 4                  # 3 rib bays, the middle one split at the crank
    assert [(q.i, q.j, q.k) for q in panels] == [(0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 2, 0)]
    q = panels[1]
    np.testing.assert_allclose(q.corners[:, 1], [64, 64, 100, 100])
    np.testing.assert_allclose(q.corners[0, 0], p.x_le(64) + 0.2 * p.chord(64))
    # no ribs at all: one bay root to tip (split at the crank)
    assert len(skin_panels(p, Spars(3), Ribs(0))) == 2 * 2
