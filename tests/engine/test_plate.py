"""Verification of the single-panel Ritz model against closed-form and published results.

Thin plates (a/t = 500) so that first-order shear deformation differs from the
classical (Kirchhoff) references by far less than the tolerances, which are set by
the references' own precision:

* buckling, isotropic square: SSSS uniaxial k = 4 (exact, Timoshenko & Gere 1961,
  sec. 9.2), biaxial k = 2 (exact), CCCC uniaxial k = 10.07 (Levy 1942; Timoshenko &
  Gere table 9-17), SSSS pure shear k = 9.34 (Stein & Neff 1947 via Timoshenko &
  Gere; later converged value 9.325) — N_cr = k pi^2 D / b^2;
* buckling, specially orthotropic SSSS rectangle (exact, Jones 2nd ed. eq. 5.62);
* frequencies: SSSS isotropic and orthotropic Navier (exact); SFSF Levy (exact,
  Leissa 1973 "The free vibration of rectangular plates", table 5); CCCC and CFFF
  from Leissa (1969) NASA SP-160 tables 4.23 and 4.60 (Ritz upper bounds, about
  0.1 % and 0.6 % above converged values respectively);
* statics: Navier series for a uniformly loaded SSSS plate (Timoshenko &
  Woinowsky-Krieger, Theory of Plates and Shells, sec. 30: w_max = 0.00406 q a^4 / D).
"""
import dataclasses

import numpy as np
import pytest

from engine import design as spec
from engine.structures.plate import Plate

E, NU, T, A = 10.0e6, 0.3, 0.02, 10.0
D_ISO = E * T ** 3 / (12 * (1 - NU ** 2))
RHO = 0.1 / 386.088
ISO = {"E1": E, "E2": E, "G12": E / 2.6, "nu12": NU, "G13": E / 2.6, "G23": E / 2.6, "density": 0.1}
SQUARE = [[-5, -5], [5, -5], [5, 5], [-5, 5]]
CFRP = {"E1": 22.15e6, "E2": 1.38e6, "G12": 0.86e6, "nu12": 0.321, "G13": 0.86e6, "G23": 0.49e6,
        "density": 0.058}


def design(bc="SSSS", loads=None, order=10, corners=SQUARE, material=ISO, plies=None, **kw):
    d = {"kind": "plate", "name": "test", "corners": corners, "material": material,
         "plies": plies or [{"angle": 0, "thickness": T}], "bc": bc,
         "loads": loads or {"Nx": -1.0}, "analyses": ["buckling", "modes", "static"],
         "order": order}
    d.update(kw)
    return spec.from_dict(d)


def k_factor(p: Plate, b=A, D=D_ISO):
    return p.buckling().factors[0] * b ** 2 / (np.pi ** 2 * D)


def freq_param(p: Plate, n):
    f = p.modes(n).frequencies_hz
    return 2 * np.pi * f * A ** 2 * np.sqrt(RHO * T / D_ISO)


@pytest.mark.parametrize("bc, loads, k_ref, tol", [
    ("SSSS", {"Nx": -1.0}, 4.0, 0.002),
    ("SSSS", {"Nx": -1.0, "Ny": -1.0}, 2.0, 0.002),
    ("CCCC", {"Nx": -1.0}, 10.07, 0.005),
    ("SSSS", {"Nxy": 1.0}, 9.34, 0.005),
])
def test_isotropic_square_buckling_coefficients(bc, loads, k_ref, tol):
    assert k_factor(Plate(design(bc, loads, order=12))) == pytest.approx(k_ref, rel=tol)


def test_shear_buckling_sign_symmetry():
    """An isotropic square buckles under +Nxy and -Nxy at the same magnitude."""
    b = Plate(design("SSSS", {"Nxy": 1.0}, order=10)).buckling()
    assert b.factors[0] == pytest.approx(-b.negative_factors[0], rel=1e-6)


def cross_ply(n_rep=1):
    return [{"angle": a, "thickness": 0.0053} for a in [0, 90, 90, 0] * n_rep]


def test_specially_orthotropic_rectangle_buckling_closed_form():
    """[0/90/90/0] (D16 = D26 = 0), a = 20 along x, b = 10, SSSS, Nx:
    N_cr = pi^2 min_m [D11 m^2/a^2 + 2 (D12 + 2 D66)/b^2 + D22 a^2/(m^2 b^4)]."""
    a, b = 20.0, 10.0
    p = Plate(design("SSSS", {"Nx": -1.0}, order=12, corners=[[0, 0], [a, 0], [a, b], [0, b]],
                     material=CFRP, plies=cross_ply()))
    D = p.laminate.abd(np.zeros(1), np.zeros(1))[2][0]
    assert abs(D[0, 2]) < 1e-9 and abs(D[1, 2]) < 1e-9
    ncr = min(np.pi ** 2 * (D[0, 0] * m ** 2 / a ** 2 + 2 * (D[0, 1] + 2 * D[2, 2]) / b ** 2
                            + D[1, 1] * a ** 2 / (m ** 2 * b ** 4)) for m in range(1, 6))
    assert p.buckling().factors[0] == pytest.approx(ncr, rel=0.003)


def test_specially_orthotropic_frequencies_navier():
    a, b = 20.0, 10.0
    p = Plate(design("SSSS", order=12, corners=[[0, 0], [a, 0], [a, b], [0, b]],
                     material=CFRP, plies=cross_ply()))
    D = p.laminate.abd(np.zeros(1), np.zeros(1))[2][0]
    rho_h = p.laminate.inertia()[0]
    om = sorted(np.pi ** 2 * np.sqrt((D[0, 0] * (m / a) ** 4 + 2 * (D[0, 1] + 2 * D[2, 2]) * (m / a) ** 2
                                      * (n / b) ** 2 + D[1, 1] * (n / b) ** 4) / rho_h)
                for m in range(1, 9) for n in range(1, 9))
    f_ref = np.array(om[:6]) / (2 * np.pi)
    np.testing.assert_allclose(p.modes(6).frequencies_hz, f_ref, rtol=0.003)


@pytest.mark.parametrize("bc, ref, tol", [
    ("SSSS", [19.739, 49.348, 49.348, 78.957, 98.696, 98.696], 0.002),      # Navier, exact
    ("SFSF", [9.631, 16.135, 36.726, 38.945, 46.738, 70.740], 0.002),       # Levy, exact
    ("CCCC", [35.992, 73.413, 73.413, 108.27, 131.64, 132.24], 0.003),      # Leissa SP-160
    ("CFFF", [3.4917, 8.5246, 21.429, 27.331, 31.111], 0.008),             # Leissa SP-160
])
def test_isotropic_square_frequencies(bc, ref, tol):
    lam = freq_param(Plate(design(bc, order=12)), len(ref))
    np.testing.assert_allclose(lam, ref, rtol=tol)


def navier_center(q, a, D, terms=199):
    """Deflection and curvature w,xx at the centre of a uniformly loaded SSSS square."""
    w = wxx = 0.0
    for m in range(1, terms + 1, 2):
        for n in range(1, terms + 1, 2):
            c = 16 * q / (np.pi ** 6 * D * m * n * ((m / a) ** 2 + (n / a) ** 2) ** 2)
            s = np.sin(m * np.pi / 2) * np.sin(n * np.pi / 2)
            w += c * s
            wxx -= c * s * (m * np.pi / a) ** 2
    return w, wxx


def test_navier_uniform_pressure_deflection_and_strain():
    q = -0.01
    w_ref, wxx_ref = navier_center(q, A, D_ISO)
    assert w_ref == pytest.approx(0.00406 * q * A ** 4 / D_ISO, rel=2e-3)  # the textbook coefficient
    d = design("SSSS", {"pressure": q}, order=12, analyses=["static"], probes=[[0, 0]])
    p = Plate(d)
    qv = p.static()
    pr = p.probe(qv, [0.0], [0.0])[0]
    assert pr["w"] == pytest.approx(w_ref, rel=0.002)
    # Kirchhoff: top-surface strain ex = -(t/2) w,xx (curvature series converges slowly)
    assert pr["strain_top"]["ex"] == pytest.approx(-(T / 2) * wxx_ref, rel=0.01)
    assert pr["strain_bottom"]["ex"] == pytest.approx(-pr["strain_top"]["ex"], rel=1e-6)
    md = p.max_deflection(qv)
    assert md["value"] == pytest.approx(w_ref, rel=0.002) and abs(md["x"]) < 0.2 and abs(md["y"]) < 0.2


def test_point_load_equals_equivalent_pressure_resultant_far_field():
    """Linearity and load placement: a centre point load P and its own Navier series
    (Timoshenko & Woinowsky-Krieger sec. 34: w_max = 0.01160 P a^2 / D)."""
    P = -1.0
    d = design("SSSS", {"point_loads": [{"x": 0.0, "y": 0.0, "fz": P}]}, order=16, analyses=["static"])
    p = Plate(d)
    w = p.probe(p.static(), [0.0], [0.0])[0]["w"]
    assert w == pytest.approx(0.01160 * P * A ** 2 / D_ISO, rel=0.02)


def rotate_design(d: spec.PlateDesign, deg: float, shift=(3.0, -7.0)):
    """The same panel turned by `deg` about the origin and moved by `shift`."""
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    R = np.array([[c, -s], [s, c]])
    corners = tuple(tuple(R @ np.array(p) + shift) for p in d.corners)
    plies = tuple(dataclasses.replace(p, angle=p.angle + deg) if not p.steered
                  else dataclasses.replace(p, phi=(p.phi or 0.0) + deg) for p in d.plies)
    L = d.loads
    N = R @ np.array([[L.Nx, L.Nxy], [L.Nxy, L.Ny]]) @ R.T
    loads = dataclasses.replace(L, Nx=N[0, 0], Ny=N[1, 1], Nxy=N[0, 1])
    return dataclasses.replace(d, corners=corners, plies=plies, loads=loads)


VAT1 = {"preset": "VAT1", "ply_thickness": 0.0053}


@pytest.mark.parametrize("bc", ["SSSS", "CCCC", "CFFF"])
def test_rigid_rotation_and_translation_invariance(bc):
    quad = [[-5, -5], [6, -4], [4, 5], [-5, 4]]
    base = spec.from_dict({"kind": "plate", "name": "q", "corners": quad, "material": CFRP,
                           "laminate": VAT1, "bc": bc, "loads": {"Nx": -100, "Ny": -10, "Nxy": 20},
                           "order": 8})
    p0 = Plate(base)
    p1 = Plate(rotate_design(base, 30.0))
    np.testing.assert_allclose(p1.buckling().factors[:3], p0.buckling().factors[:3], rtol=1e-6)
    np.testing.assert_allclose(p1.modes(6).frequencies_hz, p0.modes(6).frequencies_hz, rtol=1e-6)


def test_corner_renumbering_invariance():
    """Listing the corners from another start (and the bc string with them) is the same panel."""
    quad = [[-5, -5], [6, -4], [4, 5], [-5, 4]]
    plies = [{"angle": a, "thickness": 0.0053} for a in (0, 45, -45, 90, 90, -45, 45, 0)]
    kw = dict(material=CFRP, plies=plies, loads={"Nx": -100, "Ny": -10}, order=10)
    p0 = Plate(design("CSFS", corners=quad, **kw))
    p1 = Plate(design("SFSC", corners=quad[1:] + quad[:1], **kw))
    np.testing.assert_allclose(p1.buckling().factors[:3], p0.buckling().factors[:3], rtol=2e-3)
    np.testing.assert_allclose(p1.modes(6).frequencies_hz, p0.modes(6).frequencies_hz, rtol=2e-3)


def test_straight_laminate_eigenvalues_decrease_monotonically_with_order():
    """Nested Legendre spaces and exact quadrature: Ritz eigenvalues are upper bounds
    that can only decrease as the order grows (Rayleigh-Ritz)."""
    plies = [{"angle": a, "thickness": 0.0053} for a in (0, 45, -45, 90, 90, -45, 45, 0)]
    prev_b, prev_f = np.inf, np.full(5, np.inf)
    for order in (6, 8, 10, 12):
        p = Plate(design("CCCC", {"Nx": -100.0}, order=order, material=CFRP, plies=plies,
                         quad_order=20))
        b, f = p.buckling().factors[0], p.modes(5).frequencies_hz
        assert b <= prev_b * (1 + 1e-9) and np.all(f <= prev_f * (1 + 1e-9))
        prev_b, prev_f = b, f


def test_steered_panel_converges_with_order():
    """VAT1 SSSS under Nx: successive differences shrink and order 14 is within 1 % of 12."""
    vals = []
    for order in (8, 10, 12, 14):
        p = Plate(spec.from_dict({"kind": "plate", "name": "v", "corners": SQUARE, "material": CFRP,
                                  "laminate": VAT1, "bc": "SSSS", "loads": {"Nx": -100}, "order": order}))
        vals.append(p.buckling().factors[0])
    d = np.abs(np.diff(vals))
    assert d[1] < d[0] and d[2] < d[1]
    assert vals[3] == pytest.approx(vals[2], rel=0.01)


def test_steered_panel_membrane_field_is_not_uniform_but_in_equilibrium():
    """VAT1 under uniform edge compression: Nx redistributes (0-degree plies at |x| = 2.5
    are stiffest) but the Galerkin solution satisfies virtual work exactly for every
    test field in the basis.  With the virtual displacement u = x (uniform strain),
    int Nx dA = oint t_x x ds = Nx_applied * area, to round-off."""
    p = Plate(spec.from_dict({"kind": "plate", "name": "v", "corners": SQUARE, "material": CFRP,
                              "laminate": VAT1, "bc": "SSSS", "loads": {"Nx": -100}, "order": 10}))
    b = p.buckling()
    N, qf = b.N, p.space.quad
    assert N[:, 0].min() < -110 and N[:, 0].max() > -90
    assert np.sum(N[:, 0] * qf.weight) == pytest.approx(-100.0 * 100.0, rel=1e-9)
    assert abs(np.sum(N[:, 2] * qf.weight)) < 1e-8 * 1e4
    assert abs(np.sum(N[:, 1] * qf.weight)) < 1e-8 * 1e4


def test_steered_section_resultant_converges_away_from_the_kink():
    """Pointwise, the section resultant int Nx dy at x = 4 in approaches the applied
    -1000 lbf as the order grows (the displacement method meets equilibrium only
    weakly; the angle law's kink at x' = 0 slows convergence near x = 0)."""
    errs = []
    y = np.linspace(-5, 5, 401)
    for order in (8, 12, 16):
        p = Plate(spec.from_dict({"kind": "plate", "name": "v", "corners": SQUARE, "material": CFRP,
                                  "laminate": VAT1, "bc": "SSSS", "loads": {"Nx": -100}, "order": order}))
        q0 = p.solve(p.traction_load(-100.0, 0.0, 0.0))
        nx = p.membrane_resultants(q0, p.space.points_xy(np.full_like(y, 4.0), y))[:, 0]
        errs.append(abs(np.trapezoid(nx, y) + 1000.0) / 1000.0)
    assert errs[2] < errs[0] and errs[2] < 0.05


def test_mechanism_is_a_clear_error():
    from engine.analysis.plate import analyze
    with pytest.raises(spec.SpecError, match="mechanism"):
        analyze(design("FFFF", {"Nx": -1.0}, order=6, analyses=["static"]))
