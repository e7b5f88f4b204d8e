"""Airfoils: NACA 4-digit equations, Selig .dat files, scaling, blending, specs.

Reference values are the 4-digit equations themselves (Abbott & von Doenhoff 1959,
section 6.4): yt = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1015 x^4),
tabulated for NACA 0012 as 4.683 % at x = 0.1 and 6.002 % at x = 0.3; mean line
m/p^2 (2 p x - x^2) ahead of p.
"""
from pathlib import Path

import numpy as np
import pytest

from engine.geometry.airfoil import NACA4, Box, ScaledAirfoil, Selig, airfoil_from_spec, blend, cosine_spacing

DATA = Path(__file__).resolve().parents[1] / "data" / "airfoils"


def test_naca0012_known_ordinates():
    a = NACA4("0012")
    # Abbott & von Doenhoff's table: 4.683 % and 6.002 % (rounded to 1e-5)
    assert a.upper(0.1) == pytest.approx(0.04683, abs=1e-5)
    assert a.upper(0.3) == pytest.approx(0.06002, abs=1e-5)
    s = np.linspace(0, 1, 11)
    np.testing.assert_allclose(a.lower(s), -a.upper(s))
    np.testing.assert_allclose(a.camber(s), 0.0)
    np.testing.assert_allclose(a.camber_slope(s), 0.0)
    assert a.max_thickness == pytest.approx(0.12, abs=1e-3)
    assert a.max_thickness_position == pytest.approx(0.30, abs=0.01)
    assert NACA4("0015").max_thickness == pytest.approx(0.15, abs=1e-3)


def test_naca_trailing_edge_options():
    # open (classic, -0.1015): yt(1) = 5 t * 0.0021; closed (-0.1036): yt(1) = 0
    assert NACA4("0012").upper(1.0) == pytest.approx(5 * 0.12 * 0.0021, rel=1e-9)
    assert NACA4("0012", closed_te=True).upper(1.0) == pytest.approx(0.0, abs=1e-12)


def test_naca2412_camber_and_surfaces():
    a = NACA4("2412")
    assert (a.m, a.p, a.t) == (0.02, 0.4, 0.12)
    assert a.camber(0.4) == pytest.approx(0.02, abs=1e-12)          # max camber m at p
    assert a.camber_slope(0.4) == pytest.approx(0.0, abs=1e-12)     # zero slope at p
    assert a.camber_slope(0.0) == pytest.approx(2 * 0.02 / 0.4)     # 2 m / p at the LE
    assert a.camber(1.0) == pytest.approx(0.0, abs=1e-12)
    # at p the mean line is level, so the perpendicular construction is vertical:
    # z_u = m + yt(0.4), yt(0.4) = 0.6 * 0.0967176 = 0.0580306
    assert a.upper(0.4) == pytest.approx(0.02 + 0.0580306, abs=2e-6)
    assert a.lower(0.4) == pytest.approx(0.02 - 0.0580306, abs=2e-6)
    # thickness() is the 2 yt law; upper - lower at the same x differs because the
    # surface points are shifted by -+yt sin(theta) in x: about yt sin(theta) (yt'_u - yt'_l)
    # ~ 3e-4 at x = 0.05 (theta = 5 deg), vanishing at x = p
    s = np.linspace(0.05, 0.95, 19)
    np.testing.assert_allclose(a.thickness(s), 2 * a.half_thickness(s))
    np.testing.assert_allclose(a.upper(s) - a.lower(s), a.thickness(s), atol=4e-4)
    # the mean of the surfaces is close to the analytic mean line away from the LE (at
    # x = 0.05 the same x-shift moves it by ~1e-3)
    s2 = np.linspace(0.2, 0.95, 16)
    np.testing.assert_allclose(0.5 * (a.upper(s2) + a.lower(s2)), a.camber(s2), atol=2e-4)
    assert a.max_thickness == pytest.approx(0.12, abs=1e-3)
    # vectorised over any shape
    assert a.upper(np.zeros((2, 3)) + 0.5).shape == (2, 3)


def test_naca_code_parsing_and_errors():
    assert NACA4("naca 2412").code == "2412"
    assert NACA4(12).code == "0012"
    for bad in ("241", "24120", "2012", "0000", "NACA24x2"):
        with pytest.raises(ValueError):
            NACA4(bad)


def test_selig_round_trip_from_generated_file():
    """tests/data/airfoils/naca2412.dat was written from NACA4('2412').coordinates(61)."""
    f = Selig.from_file(DATA / "naca2412.dat")
    a = NACA4("2412")
    assert f.name.startswith("NACA 2412")
    assert not f.normalised                    # LE within 1e-3 of 0, chord within 1e-3 of 1
    s = np.linspace(0.01, 0.99, 99)
    np.testing.assert_allclose(f.upper(s), a.upper(s), atol=5e-5)
    np.testing.assert_allclose(f.lower(s), a.lower(s), atol=5e-5)
    assert f.max_thickness == pytest.approx(a.max_thickness, abs=5e-4)
    assert f.camber(0.4) == pytest.approx(0.02, abs=2e-4)
    assert f.camber_slope(0.4) == pytest.approx(0.0, abs=5e-3)
    # and back through the design-file form
    g = airfoil_from_spec({"coordinates": f.points.tolist(), "name": "x"})
    np.testing.assert_allclose(g.upper(s), f.upper(s), atol=1e-12)


def test_selig_normalises_scaled_coordinates():
    pts = NACA4("2412").coordinates(41) * 250.0 + np.array([10.0, -3.0])   # mm, shifted
    f = Selig(pts, name="scaled")
    assert f.normalised
    ref = Selig(NACA4("2412").coordinates(41))
    s = np.linspace(0.02, 0.98, 25)
    np.testing.assert_allclose(f.upper(s), ref.upper(s), atol=2e-4)


def test_selig_errors_name_the_line():
    text = (DATA / "naca2412.dat").read_text().splitlines()
    bad = text[:5] + ["0.95 abc"] + text[5:]
    with pytest.raises(ValueError, match=r"line 6: expected two numbers"):
        Selig.from_text("\n".join(bad))
    with pytest.raises(ValueError, match="at least 10"):
        Selig.from_text("foil\n1 0\n0.5 0.05\n0 0\n0.5 -0.05\n1 0\n")
    # swap two upper-surface points: not monotone from LE to TE
    pts = [ln for ln in text[1:]]
    pts[10], pts[12] = pts[12], pts[10]
    with pytest.raises(ValueError, match=r"line \d+: the upper surface is not monotone"):
        Selig.from_text("\n".join([text[0]] + pts))
    # lower surface first (not Selig order)
    xy = NACA4("2412").coordinates(31)[::-1]
    with pytest.raises(ValueError, match="Selig order"):
        Selig(xy * [1, 1])
    with pytest.raises(ValueError, match="Lednicer"):
        Selig.from_text("foil\n31. 31.\n\n" + "\n".join(f"{x} {z}" for x, z in NACA4("0012").coordinates(31)))


def test_scaled_and_blended():
    a12, a15, a06 = NACA4("0012"), NACA4("0015"), NACA4("0006")
    s = cosine_spacing(41)
    sc = ScaledAirfoil(a12, 0.15)
    # the 4-digit thickness law is linear in t: scaling 0012 to 0.15 gives the 0015 law
    np.testing.assert_allclose(sc.thickness(s), a15.thickness(s) * 0.15 / a15.max_thickness, atol=1e-12)
    assert sc.max_thickness == 0.15
    c = ScaledAirfoil(NACA4("2412"), 0.06)
    np.testing.assert_allclose(c.camber(s), NACA4("2412").camber(s))
    assert c.max_thickness == pytest.approx(0.06)
    b = blend(a15, a06, 0.5)
    np.testing.assert_allclose(b.thickness(s), 0.5 * (a15.thickness(s) + a06.thickness(s)))
    assert b.max_thickness == pytest.approx(0.105, abs=1e-3)
    assert blend(a15, a06, 0.0) is a15 and blend(a15, a06, 1.0) is a06
    cb = blend(NACA4("2208"), NACA4("1206"), 0.5)
    assert cb.camber(0.2) == pytest.approx(0.015, abs=1e-12)
    assert cb.max_thickness == pytest.approx(0.07, abs=1e-3)


def test_box():
    b = Box(0.0833)
    s = np.linspace(0, 1, 5)
    np.testing.assert_allclose(b.upper(s), 0.04165)
    np.testing.assert_allclose(b.thickness(s), 0.0833)
    assert b.max_thickness == 0.0833
    np.testing.assert_allclose(b.camber_slope(s), 0.0)


def test_airfoil_from_spec_forms(tmp_path):
    assert isinstance(airfoil_from_spec("NACA2412"), NACA4)
    assert airfoil_from_spec("naca 2412").code == "2412"
    assert airfoil_from_spec({"naca": "2412"}).code == "2412"
    closed = airfoil_from_spec({"naca": "0012", "closed_te": True})
    assert closed.closed_te and closed.to_spec() == {"naca": "0012", "closed_te": True}
    f = airfoil_from_spec({"file": "naca2412.dat"}, base_dir=DATA)
    assert isinstance(f, Selig) and f.to_spec() == {"file": "naca2412.dat"}
    c = airfoil_from_spec({"coordinates": NACA4("0012").coordinates(21).tolist()})
    assert c.max_thickness == pytest.approx(0.12, abs=2e-3)
    t = airfoil_from_spec({"naca": "2412", "tc": 0.09})
    assert isinstance(t, ScaledAirfoil) and t.max_thickness == pytest.approx(0.09)
    assert airfoil_from_spec(t.to_spec()).max_thickness == pytest.approx(0.09)
    assert airfoil_from_spec({"box": 0.0833}).max_thickness == 0.0833
    for bad in ("clark y", {"naca": "2412", "file": "x.dat"}, {"nacca": "2412"}, 12,
                {"file": str(tmp_path / "missing.dat")}):
        with pytest.raises(ValueError):
            airfoil_from_spec(bad)


def test_airfoil_files_are_read_only_from_the_airfoil_folder(tmp_path, monkeypatch):
    """Issue 13: a file reference resolves inside the design's folder (or
    STEERWING_DATA_DIR), regular files only, bounded in size, and no error echoes what a
    file holds."""
    (tmp_path / "foils").mkdir()
    (tmp_path / "foils" / "bad.dat").write_text("root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon\n")
    (tmp_path / "foils" / "big.dat").write_bytes(b"0 0\n" * 300_000)
    monkeypatch.setenv("STEERWING_DATA_DIR", str(tmp_path / "foils"))
    for name, says in (("/etc/passwd", "outside the airfoil folder"), ("../../../../etc/passwd", "outside"),
                       ("/dev/zero", "outside"), ("missing.dat", "not found"),
                       ("bad.dat", "is not a Selig .dat airfoil"), ("big.dat", "larger than")):
        with pytest.raises(ValueError) as e:
            airfoil_from_spec({"file": name})
        assert says in str(e.value), (name, str(e.value))
        assert "daemon" not in str(e.value) and "root:x" not in str(e.value)
    assert isinstance(airfoil_from_spec({"file": "naca2412.dat"}, base_dir=DATA), Selig)
