"""Vortex lattice (engine.aero.vlm) against theory, published VLM results and an independent
lattice.  Each test names its reference and tolerance.

Verification table (ours at the meshes of the tests below; error = ours/reference - 1):

================================================  ===========  ===========  ======  ==========================
quantity                                           ours         reference    error   source (tolerance)
================================================  ===========  ===========  ======  ==========================
AVL "Simple Wing" 12x1 uniform, a = 1: CL          0.24328      0.24324      +0.02%  AVL 3.35, run 1 (CL 1 %)
   CDi (Trefftz) / Cm                              .002449/     .00245/      -0.03%  (CDi 1 %, Cm 2 %)
                                                   -.02252      -.02252      -0.00%
AVL 12x1 cosine, a = 1: CL / CDi / Cm              .23749/      .23744/      +0.02%  AVL run 2
                                                   .0024307/    .00243/      +0.03%
                                                   -.02167      -.02165      +0.08%
AVL 12x1 uniform, a = 8: CL / CDi / Cm             .80721/      .80348/      +0.46%  AVL run 3 (AVL's KJ uses
                                                   .02696/      .02696/      +0.01%  the local velocity)
                                                   -.07472      -.07399      +0.99%
AVL 12x6 uniform, a = 1: CL                        0.24458      0.24454      +0.02%  AVL run 7
AVL 12x6 cosine/cosine, a = 1: CL / Cm             .23879/      .23879/      +0.00%  AVL run 8
                                                   -.02004      -.01995      +0.44%
AVL CL_alpha (stability axes, a = 1 deg)           4.6421       4.638088     +0.09%  AVL run 9 (1 %)
45 deg swept AR 5, 4 horseshoes: CL_alpha /rad     3.4442       3.443        +0.04%  Bertin & Cummings (0.5 %)
rect. AR 8, a = 4: CL / CDi                        .31988/      .31991/      -0.01%  ring lattice (1 % / 2 %)
                                                   .0041883     .0041893     -0.03%
swept AR 6 taper 0.5 c/4 30 deg, a = 4: CL / CDi   .28134/      .28139/      -0.02%  ring lattice
                                                   .0042791     .0042817     -0.06%
business jet M 0, a = 2: CL / CDi / Cm             .27943/      .27973/      -0.11%  ring lattice
                                                   .0025826/    .0025888/    -0.24%
                                                   -.02744      -.02772      -1.0%
business jet M 0.8, a = 2: CL / CDi / Cm           .37726/      .37745/      -0.05%  ring lattice
                                                   .0047071/    .0047140/    -0.15%
                                                   -.04952      -.04983      -0.62%
rect. AR 12 CL_alpha /rad                          5.0215       5.1991       -3.4%   Prandtl lifting line,
   (AR 24 / AR 50)                                 (-1.65% / -0.77%)                 Glauert series (see test)
elliptic AR 10: e = CL^2/(pi AR CDi)               0.99975      1            -0.03%  lifting line (2 %)
   max |cl/mean - 1| over 90 % span                1.5 %        0                    (2 %)
NACA 4412 zero-lift angle, AR 50 / 100 (deg)       -4.164/      -4.1545      0.010/  thin-airfoil theory
                                                   -4.156                    0.001   (0.1 deg)
CL_alpha(M)/CL_alpha(0), AR 12, M 0.5 / 0.7        1.1218/      1.1258/      -0.35%  Helmbold with beta (2 %)
                                                   1.3014       1.3116       -0.78%
   AR 100, M 0.5 / 0.7                             1.1491/      1.1547/      -0.48%  1/beta (2 %)
                                                   1.3831       1.4003       -1.23%
================================================  ===========  ===========  ======  ==========================

No published VLM number was found for a rectangular AR 8 wing, a 30 deg swept
AR 6 taper 0.5 trapezoid or the business jet of Henson 2017 Table 6-1 (the dissertation
shows VSPAero loads only as a figure), so those three are checked against a vortex-RING
lattice written independently in this file (its own Biot-Savart, rings from quarter chord
to quarter chord, uniform spanwise spacing, Richardson-extrapolated in 1/N).
"""
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

from engine.aero import vlm as vlm_mod
from engine.aero.influence import horseshoe_velocity
from engine.aero.vlm import VortexLattice
from engine.geometry.airfoil import NACA4
from engine.geometry.planform import Planform
from engine.geometry.reference_planforms import business_jet
from engine.geometry.segment import Segment

# -- helpers -----------------------------------------------------------------------------

def rect(AR, c=10.0, airfoil="NACA0012"):
    return Planform.simple(AR * c / 2.0, c, c, 0.0, root_airfoil=airfoil)


def swept_trapezoid():
    """AR 6, taper 0.5, quarter-chord sweep 30 deg (semispan 45 in, root chord 20 in)."""
    return Planform.from_dict({"semispan": 45.0, "root_chord": 20.0, "taper": 0.5, "sweep_c4_deg": 30.0})


def glauert_rectangular(AR, n=200, a0=2 * math.pi):
    """Prandtl's lifting line for a rectangular wing by Glauert's series (odd terms,
    collocation at n stations of the half span): returns (CL_alpha per rad, e)."""
    k = np.arange(1, 2 * n, 2)
    th = (np.arange(1, n + 1) - 0.5) * (math.pi / 2) / n
    mu = a0 / (4 * AR)                        # a0 c / (4 b) with c/b = 1/AR
    M = np.sin(np.outer(th, k)) * (mu * k[None, :] + np.sin(th)[:, None])
    A = np.linalg.solve(M, mu * np.sin(th))
    delta = np.sum(k[1:] * (A[1:] / A[0]) ** 2)
    return math.pi * AR * A[0], 1.0 / (1.0 + delta)


def elliptic_planform(AR, c0=10.0, n=60):
    """An elliptic planform (symmetric about the mid-chord line) as n trapezoids with
    breaks at the cosine stations y = s (1 - cos phi)/2; tip chord 1e-3 c0."""
    s = AR * math.pi * c0 / 8.0               # S_half = pi c0 s / 4, AR = 8 s / (pi c0)
    y = s * 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, n + 1)))
    c = c0 * np.sqrt(np.clip(1.0 - (y / s) ** 2, 0.0, None))
    c[-1] = 1e-3 * c0
    x = 0.5 * (c0 - c)
    return Planform([Segment(y[i], y[i + 1], x[i], x[i + 1], c[i], c[i + 1]) for i in range(n)])


def thin_airfoil_alpha_L0_deg(af):
    """alpha_L0 = -(1/pi) int_0^pi (dz/dx)(cos th - 1) d th, x = (1 - cos th)/2."""
    f = lambda th: float(af.camber_slope(0.5 * (1 - math.cos(th)))) * (math.cos(th) - 1)  # noqa: E731
    thp = math.acos(1 - 2 * af.p) if af.p > 0 else math.pi / 2
    val = quad(f, 0, thp, limit=200)[0] + quad(f, thp, math.pi, limit=200)[0]
    return math.degrees(-val / math.pi)


def _segments(P, A, B, core=1e-10):
    """Velocity (n, m, 3) at P from unit straight vortex segments A -> B (Biot-Savart)."""
    r1 = P[:, None, :] - A[None]
    r2 = P[:, None, :] - B[None]
    c = np.cross(r1, r2)
    n1 = np.linalg.norm(r1, axis=2)
    n2 = np.linalg.norm(r2, axis=2)
    r0 = (B - A)[None]
    k = np.einsum("ijk,ijk->ij", r0, r1 / n1[..., None] - r2 / n2[..., None])
    den = np.einsum("ijk,ijk->ij", c, c) + core ** 2 * np.einsum("ijk,ijk->ij", r0, r0)
    return c * (k / (4 * math.pi * den))[..., None]


def ring_lattice(pf, alpha_deg, n_span, n_chord, mach=0.0, x_ref=None):
    """Independent reference: a uniform vortex-RING lattice on the half wing plus its
    mirror image, Prandtl-Glauert by stretching x.  Each ring runs from its panel's
    quarter chord to the next panel's quarter chord; the last ring of a strip trails
    1e4 spans downstream.  Returns (CL, CDi, Cm) on S_ref = 2 S_half, c_ref = MAC."""
    beta = math.sqrt(1 - mach * mach)
    s = pf.semispan
    ye = np.linspace(0.0, s, n_span + 1)
    ym = 0.5 * (ye[:-1] + ye[1:])
    ds = 1.0 / n_chord
    sk = np.arange(n_chord) * ds
    a, b, sc = sk + 0.25 * ds, sk + 1.25 * ds, sk + 0.75 * ds

    def X(y, f):
        return pf.x_le(y)[:, None] + f[None, :] * pf.chord(y)[:, None]

    ns, nc = n_span, n_chord
    Y0, Y1 = np.repeat(ye[:-1], nc), np.repeat(ye[1:], nc)
    Z = np.zeros(ns * nc)
    P1 = np.column_stack([X(ye[:-1], a).ravel(), Y0, Z])
    P2 = np.column_stack([X(ye[1:], a).ravel(), Y1, Z])
    P3 = np.column_stack([X(ye[1:], b).ravel(), Y1, Z])
    P4 = np.column_stack([X(ye[:-1], b).ravel(), Y0, Z])
    last = np.tile(np.arange(nc) == nc - 1, ns)
    P3[last, 0] = P2[last, 0] + 2e4 * s
    P4[last, 0] = P1[last, 0] + 2e4 * s
    C = np.column_stack([X(ym, sc).ravel(), np.repeat(ym, nc), Z])
    st = np.array([1.0 / beta, 1.0, 1.0])
    mir = np.array([1.0, -1.0, 1.0])
    Cs = C * st

    def ring(Q1, Q2, Q3, Q4):
        Q1, Q2, Q3, Q4 = (q * st for q in (Q1, Q2, Q3, Q4))
        return _segments(Cs, Q1, Q2) + _segments(Cs, Q2, Q3) + _segments(Cs, Q3, Q4) + _segments(Cs, Q4, Q1)

    w = ring(P1, P2, P3, P4)[..., 2] + ring(P2 * mir, P1 * mir, P4 * mir, P3 * mir)[..., 2]
    Ym, Sc = np.repeat(ym, nc), np.tile(sc, ns)
    d = np.arctan(pf.camber_slope(Ym, Sc)) - np.radians(pf.twist(Ym))
    al = math.radians(alpha_deg)
    g = np.linalg.solve(w, -(math.sin(al) - math.cos(al) * np.tan(d)))
    gr = g.reshape(ns, nc)
    net = np.diff(np.concatenate([np.zeros((ns, 1)), gr], axis=1), axis=1)   # bound strengths
    dy = np.diff(ye)
    S_ref, c_ref = 2 * pf.area, pf.mac
    x_ref = pf.x_le_mac + 0.25 * pf.mac if x_ref is None else x_ref
    G = gr[:, -1]                                         # strip circulation / V
    CL = 4 * np.sum(G * dy) / S_ref
    xa = 0.5 * (P1[:, 0] + P2[:, 0]).reshape(ns, nc)
    Cm = -4 * np.sum(net * dy[:, None] * (xa - x_ref)) / (S_ref * c_ref)
    shed = np.concatenate([G, [0.0]]) - np.concatenate([[G[0]], G])  # edges 0..ns: G_e - G_{e-1}
    gam = -shed
    gam[0] = 0.0                                           # the root edge: cancelled by the image
    wT = ((1 / (ym[:, None] - ye[None, :]) - 1 / (ym[:, None] + ye[None, :])) * gam[None, :]).sum(1) / (2 * math.pi)
    CDi = -2 * np.sum(G * wT * dy) / S_ref
    return CL, CDi, Cm


# -- lifting-line and thin-airfoil limits ----------------------------------------------------

def test_rectangular_AR12_lift_slope_against_lifting_line():
    """Rectangular flat plate, AR 12: CL_alpha against Prandtl's lifting line (Glauert's
    series, 200 odd terms, converged to 1e-9), Helmbold as a cross-check.

    The lattice (converged: (8, 32) and (16, 64) agree to 1e-4) gives 5.022/rad, the
    lifting line 5.199/rad: lifting-line theory is 3.4 % high at AR 12.  That is the
    theory's own O(c/b) error (a rectangular tip is a chord wide; the lifting line misses
    the chordwise spread of the load there), not the lattice's: the gap halves each time
    AR doubles (3.4 %, 1.6 %, 0.7 % at AR 12, 24, 50), and the same lattice reproduces AVL
    to 0.02 % below.  Tolerances: 4 % at AR 12, 2 % at AR 24, 1 % at AR 50, and
    AR x gap constant to 25 %.  Helmbold's 2 pi AR/(2 + sqrt(AR^2 + 4)) is an empirical fit
    for low AR and is 6 % high here (checked to 7 %)."""
    gaps = {}
    for AR, tol in ((12, 0.04), (24, 0.02), (50, 0.01)):
        cla = VortexLattice(rect(AR), 8, 64 if AR > 12 else 40).lift_curve()["CL_alpha_per_rad"]
        ll, _ = glauert_rectangular(AR)
        gaps[AR] = 1 - cla / ll
        assert 0 < gaps[AR] < tol, (AR, cla, ll)
    assert gaps[12] * 12 == pytest.approx(gaps[24] * 24, rel=0.25)
    assert gaps[24] * 24 == pytest.approx(gaps[50] * 50, rel=0.25)
    cla12 = VortexLattice(rect(12), 10, 40).lift_curve()["CL_alpha_per_rad"]
    helmbold = 2 * math.pi * 12 / (2 + math.sqrt(12 ** 2 + 4))
    assert cla12 == pytest.approx(helmbold, rel=0.07)
    assert cla12 == pytest.approx(VortexLattice(rect(12), 16, 64).lift_curve()["CL_alpha_per_rad"], rel=1e-3)


def test_elliptic_planform_span_efficiency_and_constant_cl():
    """Elliptic planform, AR 10 (60 trapezoids, straight mid-chord line), 10 x 60 lattice:
    e = CL^2/(pi AR CDi) within 2 % of 1 (lifting-line optimum; Trefftz-plane drag) and
    section cl within 2 % of its mean over the inner 90 % of the span (the elliptic
    planform's constant downwash).  Lifting-surface theory drops the load in the last
    10 % (a tip a chord wide), hence the 90 %."""
    pf = elliptic_planform(10.0)
    assert pf.aspect_ratio == pytest.approx(10.0, rel=2e-3)
    r = VortexLattice(pf, 10, 60).solve(5.0)
    assert r.e == pytest.approx(1.0, abs=0.02)
    inner = r.y_control < 0.9 * pf.semispan
    cl = r.cl[inner]
    assert np.max(np.abs(cl / cl.mean() - 1)) < 0.02
    assert cl.mean() == pytest.approx(r.CL, rel=0.01)


def test_two_dimensional_limit_of_cambered_section():
    """NACA 4412 rectangular wing, AR 50 and 100, 20 chordwise panels: the zero-lift angle
    against thin-airfoil theory alpha_L0 = -(1/pi) int (dz/dx)(cos th - 1) d th (-4.154
    deg, integrated here with scipy quad) within 0.1 deg; an untwisted wing of one section
    has the section's zero-lift angle up to O(1/AR), so the 1/AR extrapolation of the two
    must agree to 0.02 deg."""
    af = NACA4("4412")
    a_th = thin_airfoil_alpha_L0_deg(af)
    assert a_th == pytest.approx(-4.154, abs=0.002)
    a0 = {}
    for AR in (50, 100):
        a0[AR] = VortexLattice(rect(AR, 1.0, af), 20, 40).lift_curve()["alpha0_deg"]
        assert a0[AR] == pytest.approx(a_th, abs=0.1)
    a_inf = 2 * a0[100] - a0[50]
    assert a_inf == pytest.approx(a_th, abs=0.02)


# -- compressibility ---------------------------------------------------------------------------

@pytest.mark.parametrize("mach", [0.5, 0.7])
def test_prandtl_glauert_law(mach):
    """Prandtl-Glauert/Goethert: CL(M) of a wing = CL(0) of the wing stretched by 1/beta
    in x (on its own area) divided by beta; the stretched planforms are built here
    independently (chords/beta, tan(sweep)/beta) - equal to 1e-9.  For AR 12 the ratio
    CL_alpha(M)/CL_alpha(0) is within 2 % of Helmbold's finite-wing law
    (2 + sqrt(AR^2 + 4))/(2 + sqrt(AR^2 beta^2 + 4)) and for AR 100 within 2 % of 1/beta."""
    beta = math.sqrt(1 - mach ** 2)
    for pf, pfs in ((rect(12), Planform.simple(60.0, 10.0 / beta, 10.0 / beta, 0.0)),
                    (swept_trapezoid(), None)):
        if pfs is None:
            seg = pf.segments[0]
            pfs = Planform.simple(seg.span, seg.chord_root / beta, seg.chord_tip / beta,
                                  math.degrees(math.atan(math.tan(math.radians(seg.sweep_le)) / beta)))
        cm = VortexLattice(pf, 8, 32, mach=mach).solve(3.0).CL
        cs = VortexLattice(pfs, 8, 32).solve(3.0).CL / beta
        assert cm == pytest.approx(cs, rel=1e-9)
    AR = 12
    ratio = (VortexLattice(rect(AR), 8, 40, mach=mach).lift_curve()["CL_alpha_per_rad"]
             / VortexLattice(rect(AR), 8, 40).lift_curve()["CL_alpha_per_rad"])
    helmbold = (2 + math.sqrt(AR ** 2 + 4)) / (2 + math.sqrt(AR ** 2 * beta ** 2 + 4))
    assert ratio == pytest.approx(helmbold, rel=0.02)
    ratio100 = (VortexLattice(rect(100, 1.0), 4, 80, mach=mach).lift_curve()["CL_alpha_per_rad"]
                / VortexLattice(rect(100, 1.0), 4, 80).lift_curve()["CL_alpha_per_rad"])
    assert ratio100 == pytest.approx(1 / beta, rel=0.02)


def test_mach_limits():
    with pytest.raises(ValueError, match="subsonic"):
        VortexLattice(rect(8), 4, 8, mach=1.0)
    with pytest.raises(ValueError, match="subsonic"):
        VortexLattice(rect(8), 4, 8, mach=1.3)
    with pytest.raises(ValueError, match=">= 0"):
        VortexLattice(rect(8), 4, 8, mach=-0.1)


# -- properties ------------------------------------------------------------------------------

@pytest.mark.parametrize("mesh", [(4, 16, "uniform"), (8, 32, "uniform"), (12, 48, "cosine")])
def test_symmetric_section_zero_lift_and_antisymmetry(mesh):
    """Symmetric section (NACA 0012, swept tapered, twist-free): CL = Cm = 0 at alpha = 0
    (to 1e-12), CL > 0 for alpha > 0, and CL, CDi, Cm odd/even/odd in alpha on every mesh."""
    nc, ns, sc = mesh
    pf = Planform.simple(60.0, 12.0, 6.0, 25.0, root_airfoil="NACA0012")
    lat = VortexLattice(pf, nc, ns, spacing_chord=sc)
    r0, rp, rm = lat.solve(0.0), lat.solve(4.0), lat.solve(-4.0)
    assert abs(r0.CL) < 1e-12 and abs(r0.Cm) < 1e-12 and abs(r0.CDi) < 1e-14
    assert rp.CL > 0 and rp.lift_lbf > 0 and rp.CDi > 0
    assert rm.CL == pytest.approx(-rp.CL, rel=1e-12)
    assert rm.Cm == pytest.approx(-rp.Cm, rel=1e-12)
    assert rm.CDi == pytest.approx(rp.CDi, rel=1e-12)


def test_mirror_images_equal_an_explicit_full_span_lattice():
    """The half lattice with images (shared trailing legs, planar kernel) against the
    full-span lattice built from horseshoe_velocity (general 3-D kernel, no symmetry):
    the full-span circulation is symmetric and equals the half-wing one to 1e-10."""
    pf = Planform.from_dict({"segments": [
        {"span": 50.0, "root_chord": 30.0, "tip_chord": 20.0, "sweep_le_deg": 30.0, "twist_deg": [2.0, 0.0],
         "airfoil": "NACA2412"},
        {"span": 40.0, "tip_chord": 8.0, "sweep_le_deg": 20.0, "twist_deg": [None, -2.0]}]})
    lat = VortexLattice(pf, 5, 16, mach=0.6)
    g = lat.solve_rhs(lat.rhs(3.0))
    st = np.array([1 / lat.beta, 1.0, 1.0])
    mir = lambda p: p * np.array([1.0, -1.0, 1.0])   # noqa: E731
    A = np.vstack([lat.A, mir(lat.B)]) * st
    B = np.vstack([lat.B, mir(lat.A)]) * st
    C = np.vstack([lat.C, mir(lat.C)]) * st
    n = np.vstack([lat.normal, lat.normal])
    V = horseshoe_velocity(C, A, B)
    aic = V[..., 2] * n[:, 2:3]
    gf = np.linalg.solve(aic, np.concatenate([lat.rhs(3.0)] * 2))
    m = lat.n_panels
    assert np.allclose(gf[:m], gf[m:], rtol=1e-10, atol=1e-12 * np.abs(g).max())
    assert np.allclose(gf[:m], g, rtol=1e-10, atol=1e-12 * np.abs(g).max())


def test_camber_surface_option():
    """surface='camber' puts the lattice on the twisted mean surface (general 3-D kernel):
    for a symmetric untwisted section it is the planar lattice to 1e-12; for the business
    jet's 2 % camber it changes CL by < 1 % (small-disturbance consistency)."""
    pf = Planform.simple(60.0, 10.0, 5.0, 20.0, root_airfoil="NACA0012")
    a, b = VortexLattice(pf, 6, 20).solve(4.0), VortexLattice(pf, 6, 20, surface="camber").solve(4.0)
    assert b.CL == pytest.approx(a.CL, rel=1e-12) and b.CDi == pytest.approx(a.CDi, rel=1e-12)
    pf = business_jet()
    for mach in (0.0, 0.8):
        a = VortexLattice(pf, 8, 32, mach=mach).solve(4.0)
        b = VortexLattice(pf, 8, 32, mach=mach, surface="camber").solve(4.0)
        assert b.CL == pytest.approx(a.CL, rel=0.01)


def test_force_and_moment_balance():
    """Business jet at M 0.8, q = 1.223 psi (40,000 ft): sum of panel forces = half-wing
    lift = q S_ref/2 CL = root shear; pressure x area = panel force; the root bending
    moment from the panels = the integral of the (strip-constant) span load times y;
    shear and moment vanish at the tip; the torque about the constant line x = x_ref
    at the root = the half-wing pitching moment Cm q S_half c_ref (all to 1e-10)."""
    q = 1.2230635
    lat = VortexLattice(business_jet(), 10, 40, mach=0.8)
    r = lat.solve(2.0, q_psi=q)
    S_half = lat.S_ref / 2
    assert r.force_lbf.sum() == pytest.approx(r.lift_lbf, rel=1e-12)
    assert r.lift_lbf == pytest.approx(q * S_half * r.CL, rel=1e-12)
    assert r.root_shear_lbf == pytest.approx(r.lift_lbf, rel=1e-12)
    assert np.allclose(r.pressure_psi * r.area, r.force_lbf, rtol=1e-12)
    y0, y1 = r.y_edges[:-1], r.y_edges[1:]
    assert r.root_bending_lbf_in == pytest.approx(np.sum(r.lift_per_span * (y1 ** 2 - y0 ** 2) / 2), rel=1e-10)
    assert r.shear_lbf[-1] == 0.0 and abs(r.bending_lbf_in[-1]) < 1e-9 * r.root_bending_lbf_in
    assert np.all(np.diff(r.shear_lbf) <= 1e-9)
    # the moment at an interior station from its definition
    e = 17
    out = r.y_force > r.y_edges[e]
    assert r.bending_lbf_in[e] == pytest.approx(np.sum(r.force_lbf[out] * (r.y_force[out] - r.y_edges[e])), rel=1e-10)
    rt = lat.solve(2.0, q_psi=q, torque_axis=lambda y: np.full_like(y, lat.x_ref))
    assert rt.root_torque_lbf_in == pytest.approx(r.moment_lbf_in, rel=1e-10)
    assert r.moment_lbf_in == pytest.approx(r.Cm * q * S_half * r.c_ref, rel=1e-12)
    # torques about two axes differ by V (x_a - x_b): the LE (f = 0) against c/4
    r0 = lat.solve(2.0, q_psi=q, torque_axis=0.0)
    dx = 0.0 - 0.25 * business_jet().chord(r.y_edges)
    assert np.allclose(r0.torque_lbf_in - r.torque_lbf_in, r.shear_lbf * dx, rtol=1e-9, atol=1e-6)
    assert np.allclose(r0.x_torque_axis, business_jet().x_le(r.y_edges))
    # panel geometry: areas sum to the half-wing area; corners give the same areas
    assert r.area.sum() == pytest.approx(business_jet().area, rel=1e-12)
    P = lat.panel_corners()
    shoelace = 0.5 * np.abs(np.sum(P[:, :, 0] * np.roll(P[:, :, 1], -1, axis=1)
                                   - np.roll(P[:, :, 0], -1, axis=1) * P[:, :, 1], axis=1))
    assert np.allclose(shoelace, r.area, rtol=1e-10)


@pytest.mark.parametrize("case", ["rect AR 8", "swept AR 6", "business jet M0.8"])
def test_mesh_convergence(case):
    """CL and CDi change by < 0.5 % between (n_chord, n_span) = (8, 32) and (12, 48)
    (observed: flat wings < 0.1 %).  Exception, stated: the cambered business jet
    (NACA 2208, maximum camber at 20 % chord) at its 2 deg design angle, where camber
    carries 40 % of the lift - the zero-lift angle needs >= 12 chordwise panels (error
    0.02 deg at 8), so CL moves 0.3 % and CDi 0.5 % (tolerance 1 %); from (12, 48) to
    (24, 96) both move < 0.25 %."""
    pf, mach, alpha, tol = {"rect AR 8": (rect(8), 0.0, 4.0, 0.005),
                            "swept AR 6": (swept_trapezoid(), 0.0, 4.0, 0.005),
                            "business jet M0.8": (business_jet(), 0.8, 2.0, 0.01)}[case]
    a = VortexLattice(pf, 8, 32, mach=mach).solve(alpha)
    b = VortexLattice(pf, 12, 48, mach=mach).solve(alpha)
    assert b.CL == pytest.approx(a.CL, rel=0.005)
    assert b.CDi == pytest.approx(a.CDi, rel=tol)
    if case.startswith("business"):
        c = VortexLattice(pf, 24, 96, mach=mach).solve(alpha)
        assert c.CL == pytest.approx(b.CL, rel=0.0025)
        assert c.CDi == pytest.approx(b.CDi, rel=0.0025)


def test_cranked_planform_strips_respect_breaks():
    """Strip edges include every segment break, no strip straddles one, and every
    segment gets at least one strip (so n_span may grow)."""
    pf = Planform.from_dict({"segments": [{"span": 30.0, "root_chord": 40.0, "tip_chord": 30.0, "sweep_le_deg": 35},
                                          {"span": 70.0, "tip_chord": 12.0, "sweep_le_deg": 25},
                                          {"span": 2.0, "tip_chord": 11.0, "sweep_le_deg": 25}]})
    for sp in ("cosine", "sine", "uniform"):
        lat = VortexLattice(pf, 4, 20, spacing_span=sp)
        for yb in pf.breaks:
            assert np.min(np.abs(lat.y_edges - yb)) < 1e-12
        k = pf.segment_index(lat.y_strip)
        assert np.all((lat.y_edges[:-1] >= pf.breaks[k] - 1e-12) & (lat.y_edges[1:] <= pf.breaks[k + 1] + 1e-12))
        assert lat.n_span == 20
    assert VortexLattice(pf, 2, 2).n_span == 3
    with pytest.raises(ValueError, match="spacing_span"):
        VortexLattice(pf, 2, 8, spacing_span="log")
    with pytest.raises(ValueError, match="spacing_chord"):
        VortexLattice(pf, 2, 8, spacing_chord="sine")


def test_spanwise_spacings_agree():
    """Cosine, sine and uniform spanwise spacing converge to the same answer: at 48
    strips sine is within 0.3 % and uniform (slower, O(1/N)) within 1.5 % of cosine."""
    pf = swept_trapezoid()
    ref = VortexLattice(pf, 8, 48).solve(4.0)
    for sp, tol in (("sine", 0.003), ("uniform", 0.015)):
        r = VortexLattice(pf, 8, 48, spacing_span=sp).solve(4.0)
        assert r.CL == pytest.approx(ref.CL, rel=tol)
        assert r.CDi == pytest.approx(ref.CDi, rel=tol)


# -- published vortex-lattice results ---------------------------------------------------------

AVL_WING = dict(S_ref=30.0, c_ref=2.0, b_ref=15.0, x_ref=0.5)


@pytest.mark.parametrize("n_chord, spacing_span, spacing_chord, alpha, CL, CDi, Cm", [
    (1, "uniform", "uniform", 1.0, 0.24324, 0.00245, -0.02252),     # AVL run 1
    (1, "cosine", "uniform", 1.0, 0.23744, 0.00243, -0.02165),      # AVL run 2
    (1, "uniform", "uniform", 8.0, 0.80348, 0.02696, -0.07399),     # AVL run 3
    (6, "uniform", "uniform", 1.0, 0.24454, 0.00248, -0.02091),     # AVL run 7
    (6, "cosine", "cosine", 1.0, 0.23879, 0.0024626, -0.01995),     # AVL run 8
])
def test_against_avl(n_chord, spacing_span, spacing_chord, alpha, CL, CDi, Cm):
    """AVL 3.35 on its "Simple Wing" (test/avl/simplewing1.avl of byuflowlab/
    VortexLattice.jl; the numbers are the AVL outputs asserted in that repository's
    test/runtests.jl, "AVL - Run 1/2/3/7/8"): half span 7.5, chords 2.2 -> 1.8, LE
    x 0 -> 0.4, incidence 2 deg, 12 spanwise strips, S_ref 30, c_ref 2, b_ref 15,
    x_ref 0.5; CL = CLtot, CDi = CDff (Trefftz plane), Cm = Cmtot.

    Same lattice here (12 strips, 1 or 6 chordwise).  Tolerances: CL 1 %, CDi 1 %, Cm 2 %
    (tighter than the required 2 % / 5 %; the alpha = 8 deg case differs by 0.5 % in CL and
    1 % in Cm because AVL's Kutta-Joukowski force uses the local (induced + free) velocity)."""
    pf = Planform([Segment(0.0, 7.5, 0.0, 0.4, 2.2, 1.8, 2.0, 2.0)])
    lat = VortexLattice(pf, n_chord, 12, spacing_span=spacing_span, spacing_chord=spacing_chord, **AVL_WING)
    r = lat.solve(alpha)
    assert r.CL == pytest.approx(CL, rel=0.01)
    assert r.CDi == pytest.approx(CDi, rel=0.01)
    assert r.Cm == pytest.approx(Cm, rel=0.02)


def test_avl_lift_slope():
    """AVL 3.35 stability-axis CL_alpha of the same wing at alpha = 1 deg, 12 x 1 uniform:
    4.638088/rad (VortexLattice.jl test/runtests.jl, "AVL - Run 9"); ours is the local
    slope dCL/dalpha of the exact sin/cos lift curve at 1 deg; tolerance 1 %."""
    pf = Planform([Segment(0.0, 7.5, 0.0, 0.4, 2.2, 1.8, 2.0, 2.0)])
    lat = VortexLattice(pf, 1, 12, spacing_span="uniform", **AVL_WING)
    lc = lat.lift_curve()
    slope = lc["Cs"] * math.cos(math.radians(1.0)) - lc["Cc"] * math.sin(math.radians(1.0))
    assert slope == pytest.approx(4.638088, rel=0.01)
    assert lc["alpha0_deg"] == pytest.approx(-2.0, abs=1e-9)   # flat plate at 2 deg incidence


def test_bertin_cummings_swept_wing_example():
    """Bertin & Cummings, *Aerodynamics for Engineers*, worked vortex-lattice example:
    45 deg swept wing, AR 5, taper 1, four horseshoe vortices on the half wing (one
    chordwise): CL_alpha = 3.443/rad.  Same lattice here; tolerance 0.5 %.  Refined
    lattices converge to 3.18/rad."""
    pf = Planform.simple(2.5, 1.0, 1.0, 45.0)
    cla = VortexLattice(pf, 1, 4, spacing_span="uniform").lift_curve()["CL_alpha_per_rad"]
    assert cla == pytest.approx(3.443, rel=0.005)
    fine = VortexLattice(pf, 12, 48).lift_curve()["CL_alpha_per_rad"]
    assert fine == pytest.approx(3.18, rel=0.01)


@pytest.mark.parametrize("case", ["rect AR 8", "swept AR 6 taper 0.5", "business jet M0", "business jet M0.8"])
def test_against_independent_ring_lattice(case):
    """No published VLM numbers were found for these planforms (see the module docstring),
    so the reference is the vortex-ring lattice of this file (uniform 32 and 64 strips x
    8 chordwise, Richardson-extrapolated in 1/N).  Ours: 8 x 40 cosine (the same chordwise
    count: a cambered wing's Cm converges slowly chordwise).  Tolerances CL 1 %, CDi 2 %,
    Cm 2 % or 1e-4 (the brief's are 2 % / 5 %); observed CL, CDi < 0.3 %, Cm <= 1 % (the
    swept flat wing's Cm is 5e-4, within 1e-4)."""
    pf, alpha, mach = {"rect AR 8": (rect(8), 4.0, 0.0),
                       "swept AR 6 taper 0.5": (swept_trapezoid(), 4.0, 0.0),
                       "business jet M0": (business_jet(), 2.0, 0.0),
                       "business jet M0.8": (business_jet(), 2.0, 0.8)}[case]
    r = VortexLattice(pf, 8, 40, mach=mach).solve(alpha)
    lo = ring_lattice(pf, alpha, 32, 8, mach)
    hi = ring_lattice(pf, alpha, 64, 8, mach)
    CL, CDi, Cm = (2 * h - coarse for h, coarse in zip(hi, lo))
    assert r.CL == pytest.approx(CL, rel=0.01)
    assert r.CDi == pytest.approx(CDi, rel=0.02)
    assert r.Cm == pytest.approx(Cm, rel=0.02, abs=1e-4)


# -- solver API: right-hand sides, reuse, trim -------------------------------------------------

def test_factorisation_is_reused(monkeypatch):
    """One lu_factor per lattice; solves, sweeps and trims only back-substitute; multi-
    column solve_rhs equals column-by-column solves; sweep equals solve."""
    calls = []
    real = vlm_mod.lu_factor
    monkeypatch.setattr(vlm_mod, "lu_factor", lambda a, **k: calls.append(1) or real(a, **k))
    lat = VortexLattice(business_jet(), 6, 24, mach=0.5)
    alphas = [-2.0, 0.0, 2.0, 4.0, 6.0]
    rs = lat.sweep(alphas, q_psi=2.0)
    for a, r in zip(alphas, rs):
        assert r.CL == pytest.approx(lat.solve(a, q_psi=2.0).CL, rel=1e-13, abs=1e-15)
    R = np.column_stack([lat.rhs(a) for a in alphas])
    G = lat.solve_rhs(R)
    for i, a in enumerate(alphas):
        assert np.allclose(G[:, i], lat.solve_rhs(lat.rhs(a)), rtol=1e-13, atol=1e-15)
    lat.trim(CL_required=0.4)
    lat.trim(lift_lbf=5000.0, q_psi=1.2)
    assert len(calls) == 1


def test_extra_normalwash_and_twist():
    """extra_normalwash is an onset normal velocity / V added like sin(alpha): for a flat
    plate, (alpha, extra = e) equals alpha' with sin(alpha') = sin(alpha) + e; a uniform
    nose-up twist theta equals alpha + theta (up to the 1/cos(theta) of the tilted
    normal); the aeroelastic sign (nose-up structural
    twist theta -> extra = +theta) raises the lift.  All to 1e-12."""
    pf = Planform.simple(40.0, 10.0, 6.0, 15.0, root_airfoil="NACA0012")
    lat = VortexLattice(pf, 6, 24)
    e = 0.01
    r1 = lat.solve(3.0, extra_normalwash=np.full(lat.n_panels, e))
    a2 = math.degrees(math.asin(math.sin(math.radians(3.0)) + e))
    assert r1.CL == pytest.approx(lat.solve(a2).CL, rel=1e-12)
    # the twisted surface's normal n = (sin theta, 0, cos theta) on the planar lattice:
    # CL(alpha; theta) = CL_flat(alpha + theta) / cos(theta) exactly (AVL's convention too)
    tw = VortexLattice(Planform.simple(40.0, 10.0, 6.0, 15.0, twist_root=1.5, twist_tip=1.5,
                                       root_airfoil="NACA0012"), 6, 24)
    assert tw.solve(2.0).CL == pytest.approx(lat.solve(3.5).CL / math.cos(math.radians(1.5)), rel=1e-12)
    theta = np.where(lat.y_collocation > 20.0, math.radians(1.0), 0.0)    # outboard nose up
    assert lat.solve(2.0, extra_normalwash=theta).CL > lat.solve(2.0).CL
    with pytest.raises(ValueError, match="shape"):
        lat.solve(2.0, extra_normalwash=np.zeros(lat.n_panels + 1))
    # solve_rhs / result round trip
    g = lat.solve_rhs(lat.rhs(2.0, theta))
    assert lat.result(g, 2.0).CL == pytest.approx(lat.solve(2.0, extra_normalwash=theta).CL, rel=1e-14)
    assert lat.collocation.shape == (lat.n_panels, 2)


def test_trim():
    """Trim is exact in the linear model with two basis solves: the returned solution has
    the required CL (1e-10), for a CL or a half-wing lift; CL_alpha and alpha_0 are
    reported; a CL beyond the linear range (|CL| > 1.2) comes back with a warning and
    in_linear_range False; an unreachable CL raises ValueError."""
    lat = VortexLattice(business_jet(), 10, 40, mach=0.8)
    t = lat.trim(CL_required=0.5)
    assert t.CL == pytest.approx(0.5, rel=1e-10)
    assert t.trim["in_linear_range"] and t.warning is None
    assert lat.solve(t.trim["alpha_deg"]).CL == pytest.approx(0.5, rel=1e-10)
    lc = lat.lift_curve()
    assert lat.solve(lc["alpha0_deg"]).CL == pytest.approx(0.0, abs=1e-12)
    assert -3.0 < t.trim["alpha0_deg"] < 0.0                # positive camber
    assert t.trim["CL_alpha_per_deg"] == pytest.approx(t.trim["CL_alpha_per_rad"] * math.pi / 180)
    da = 1e-4
    fd = (lat.solve(t.alpha_deg + da).CL - lat.solve(t.alpha_deg - da).CL) / math.radians(2 * da)
    assert t.trim["CL_alpha_per_rad"] == pytest.approx(fd, rel=1e-6)
    # half-wing lift at 40,000 ft, M 0.8: n W / 2 = 2.5 x 45,000 / 2 lbf needs CL = 3.9
    q = 1.2230635
    t2 = lat.trim(lift_lbf=2.5 * 45000 / 2, q_psi=q)
    assert t2.lift_lbf == pytest.approx(2.5 * 45000 / 2, rel=1e-10)
    assert not t2.trim["in_linear_range"] and "linear-range" in t2.warning
    t3 = lat.trim(lift_lbf=8000.0, q_psi=q)
    assert t3.lift_lbf == pytest.approx(8000.0, rel=1e-10) and t3.trim["in_linear_range"]
    t4 = lat.trim(CL_required=1.3)
    assert "CL = 1.300" in t4.warning and not t4.trim["in_linear_range"]
    with pytest.raises(ValueError, match="cannot be reached"):
        lat.trim(CL_required=50.0)
    with pytest.raises(ValueError, match="exactly one"):
        lat.trim(CL_required=0.5, lift_lbf=100.0)
    assert lat.solve(14.0).warning and "alpha" in lat.solve(14.0).warning


def test_result_is_json_ready():
    r = VortexLattice(business_jet(), 4, 16).trim(CL_required=0.3, q_psi=1.1)
    d = r.to_dict()
    s = json.dumps(d, allow_nan=False)
    back = json.loads(s)
    assert back["CL"] == pytest.approx(0.3)
    assert len(back["force_lbf"]) == 64 and len(back["shear_lbf"]) == 17
    assert back["root_shear_lbf"] == pytest.approx(r.lift_lbf)
    assert back["units"]["force_lbf"] == "lbf"
    assert json.dumps(VortexLattice(business_jet(), 2, 4).result(np.zeros(8)).to_dict(), allow_nan=False)
