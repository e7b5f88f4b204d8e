"""Gauge rules as the dissertation states them (section 6.2): each ply layer >= 0.005 in,
"unless the laminate was modeled as a single layer, in which case it was constrained to
a value of 0.020 inches" (the whole laminate); and t_max bounds the peak laminate
thickness, not each Legendre coefficient.  References are hand values of the thickness
law t(xi, eta) = sum t_ij P_i(xi) P_j(eta) at the gauge points."""
import numpy as np
import pytest

from engine.design.presets import load_design
from engine.sizing import SizingOptions, SizingProblem
from engine.sizing.options import GAUGE_DEFAULT, T_MIN_BY_RULE


def problem(**kw):
    d = load_design("business-jet")
    d["order"] = 4
    opts = dict(family="UD", n_layers=1, nt=(3, 3), check_points=(3, 4), load_factors=(2.5,),
                use_design_loads=False)
    opts.update(kw)
    return SizingProblem(d, SizingOptions(**opts))


def uniform(p, t):
    """x with every layer group at a uniform thickness t (in): t00 = t, others 0."""
    x = np.zeros(p.nx)
    for gi in range(len(p.groups)):
        x[gi * p.nc] = t
    return x


def slack(p, x):
    A, lb = p.linear_constraints()
    return float(np.min(A @ x - lb))


def test_defaults_are_the_dissertations():
    assert GAUGE_DEFAULT == {4: "layer", 1: "laminate"}
    assert T_MIN_BY_RULE == {"layer": 0.005, "laminate": 0.020}
    assert SizingOptions(n_layers=1).gauge_rule == "laminate" and SizingOptions(n_layers=1).gauge_min == 0.020
    assert SizingOptions(n_layers=4).gauge_rule == "layer" and SizingOptions(n_layers=4).gauge_min == 0.005
    with pytest.raises(ValueError, match="gauge"):
        SizingOptions(gauge="ply")


def test_one_layer_laminate_rule_is_on_the_whole_laminate():
    """60/30/10 one-layer skin: the laminate rule allows t = 0.020 in (slack 0); the layer
    rule at the same 0.020 in per ply needs t = 0.020 / 0.10 = 0.200 in (the 90 share)."""
    p = problem()
    assert slack(p, uniform(p, 0.020)) == pytest.approx(0.0, abs=1e-12)
    assert slack(p, uniform(p, 0.0199)) == pytest.approx(-1e-4, rel=1e-6)
    q = problem(gauge="layer", t_min=0.020)
    assert slack(q, uniform(q, 0.200)) == pytest.approx(0.0, abs=1e-12)
    assert slack(q, uniform(q, 0.100)) < 0


def test_four_layers_each_layer_or_the_laminate():
    """Four layers (+-45 linked): the layer rule needs each layer >= 0.005 in; the laminate
    rule lets a layer go to zero while the skin total (t0 + 2 t45 + t90) >= t_min."""
    p = problem(n_layers=4)
    assert slack(p, uniform(p, 0.005)) == pytest.approx(0.0, abs=1e-12)
    x = uniform(p, 0.010)
    x[0] = 0.0                                    # the 0 deg group (both skins linked) at zero
    assert slack(p, x) < 0
    q = problem(n_layers=4, gauge="laminate", t_min=0.020)
    assert slack(q, x) == pytest.approx(0.0, abs=1e-12)   # total 0.030 >= 0.020; the 0 layer at its floor 0
    x[0] = -0.001
    assert slack(q, x) == pytest.approx(-0.001, abs=1e-12)
    assert slack(q, uniform(q, 0.0049)) == pytest.approx(4 * 0.0049 - 0.020, abs=1e-12)


def test_t_max_bounds_the_peak_not_each_coefficient():
    """t = 1.0 + 0.9 P_1(eta) (root 0.1, tip 1.9 in) is feasible under t_max = 2 in;
    1.15 + 0.95 P_1 (root 0.2, tip 2.1 in) is 0.1 in over.  The box bounds are implied by the
    peak limit, |t_ij| <= (2i+1)(2j+1) t_max: every law with a 2 in peak lies inside them."""
    p = problem(t_max=2.0)
    x = uniform(p, 1.0)
    x[1] = 0.9                                    # t_01: linear in eta
    assert slack(p, x) >= -1e-12
    x[0], x[1] = 1.15, 0.95                       # root 0.2 in, a 2.1 in peak at the tip
    assert slack(p, x) == pytest.approx(-0.1, abs=1e-9)
    lo, hi = np.array(p.bounds()).T
    nt = p.opts.nt
    i, j = np.meshgrid(np.arange(nt[0]), np.arange(nt[1]), indexing="ij")
    implied = ((2 * i + 1) * (2 * j + 1)).ravel() * 2.0
    assert hi[0] == 2.0 and lo[0] == 0.0
    np.testing.assert_allclose(hi[1:p.nc], implied[1:])
    np.testing.assert_allclose(lo[1:p.nc], -implied[1:])
    # any law with peak <= t_max lies inside the box: random laws scaled to a 2 in peak
    rng = np.random.default_rng(1)
    xi = np.linspace(-1, 1, 41)
    P = np.polynomial.legendre.legvander(xi, nt[0] - 1)
    for _ in range(200):
        c = rng.normal(size=nt)
        peak = np.abs(P @ c @ P.T).max()
        c *= 2.0 / peak
        assert np.all(np.abs(c.ravel()[1:]) <= hi[1:p.nc] + 1e-12)
