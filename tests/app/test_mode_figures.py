"""The mode figure draws what the mode does: an in-plane mode as its deformed planform (u, v),
not as w (issue 16: "1st in-plane" looked like a twisted bending mode)."""
from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
import pytest

import engine
from app.wing_figures.modes import mode_figure
from engine.design.presets import load_design


@pytest.fixture(scope="module")
def jet():
    d = load_design("business-jet")
    d.update(order=6, n_modes=10, analyses=["modes"])
    return engine.run(d)


def test_the_engine_gives_in_plane_modes_their_u_v_shape(jet):
    m = jet["modes"]
    for label, part, shape in zip(m["labels"], m["participation"], m["inplane"]):
        assert (shape is not None) == ("in-plane" in label) == (part["inplane"] > 0.5)
        if shape is not None:
            mag = np.hypot(np.concatenate([np.ravel(a) for a in shape["u"]]),
                           np.concatenate([np.ravel(b) for b in shape["v"]]))
            assert mag.max() == pytest.approx(1.0)


def test_an_in_plane_mode_is_drawn_from_above_with_its_deformed_planform(jet):
    m = jet["modes"]
    k = next(i for i, lab in enumerate(m["labels"]) if "in-plane" in lab)
    fig = mode_figure(jet, k)
    assert not any(isinstance(t, go.Surface) for t in fig.data)
    deformed = [t for t in fig.data if t.legendgroup == "deformed"]
    outline = next(t for t in fig.data if t.name == "undeformed outline")
    assert deformed and "in-plane" in fig.layout.title.text
    # the deformed grid lines differ from the undeformed grid by s (u, v), s = 8 % of the span
    x0 = np.asarray(jet["grid"]["x"][0], float)
    y0 = np.asarray(jet["grid"]["y"][0], float)
    u = np.asarray(m["inplane"][k]["u"][0], float)
    s = 0.08 * max(np.ptp(x0), np.ptp(y0))
    # every grid line is in one trace, lines separated by gaps (None): the first line first
    assert len(deformed) == 1
    first_line = list(deformed[0].y)[:len(x0[0])]
    np.testing.assert_allclose(np.asarray(first_line, float), x0[0] + s * u[0], rtol=1e-12)
    assert list(deformed[0].y)[len(x0[0])] is None
    assert len(outline.x) > 4
    # in 3D too, an in-plane mode is drawn from above
    assert not any(isinstance(t, go.Surface) for t in mode_figure(jet, k, "3d").data)
    # a bending mode: a plan-view map of w by default, a 3D surface of w on request
    b = next(i for i, lab in enumerate(m["labels"]) if "bending" in lab)
    assert [t.type for t in mode_figure(jet, b).data][0] == "heatmap"
    assert any(isinstance(t, go.Surface) for t in mode_figure(jet, b, "3d").data)


def test_the_plan_view_draws_w_and_its_nodal_lines(jet):
    """The plan view's heatmap is w / max|w| on [-1, 1]; its dotted nodal lines are where the
    engine's w changes sign: every point of them lies on a grid-cell edge whose end values
    have opposite signs, at the linear-interpolation zero (to 1e-9 in), or is a grid point
    where w is zero (|w| <= 1e-6 max|w|)."""
    m = jet["modes"]
    k = next(i for i, lab in enumerate(m["labels"]) if "bending" in lab and "2nd" in lab) \
        if any("2nd" in lab and "bending" in lab for lab in m["labels"]) else 1
    fig = mode_figure(jet, k)
    heat = fig.data[0]
    assert heat.zmin == -1 and heat.zmax == 1 and heat.colorbar.title.text == "w / max|w|"
    nodal = next(t for t in fig.data if t.name == "nodal line (w = 0)")
    X = np.asarray(jet["grid"]["x"][0], float)
    Y = np.asarray(jet["grid"]["y"][0], float)
    W = np.asarray(m["shapes"][k][0], float)
    pts = [(x, y) for y, x in zip(nodal.x, nodal.y) if x is not None]
    assert pts, "a mode above the first has a nodal line"
    tol = 1e-6 * np.abs(W).max()
    edges = [(X[i, j], Y[i, j]) for i, j in zip(*np.nonzero(np.abs(W) <= tol))]
    ny, nx = W.shape
    for i in range(ny):
        for j in range(nx):
            for di, dj in ((0, 1), (1, 0)):
                if i + di < ny and j + dj < nx and W[i, j] * W[i + di, j + dj] < 0 \
                        and min(abs(W[i, j]), abs(W[i + di, j + dj])) > tol:
                    t = W[i, j] / (W[i, j] - W[i + di, j + dj])
                    edges.append((X[i, j] + t * (X[i + di, j + dj] - X[i, j]),
                                  Y[i, j] + t * (Y[i + di, j + dj] - Y[i, j])))
    edges = np.asarray(edges)
    for x, y in pts:
        assert np.min(np.hypot(edges[:, 0] - x, edges[:, 1] - y)) < 1e-9


def test_zero_contour_of_a_linear_field_is_a_straight_line():
    """w = x - 0.37 on a 5 x 7 grid: the zero line is x = 0.37 exactly, one piece per cell row;
    w = (x - 0.5)(y - 1.03) (a saddle): two lines, x = 0.5 and y = 1.03."""
    from app.wing_figures.result_grid import zero_contour

    X, Y = np.meshgrid(np.linspace(0, 1, 5), np.linspace(0, 2, 7))
    xs, ys = zero_contour([(X, Y, X - 0.37)])
    pts = [x for x in xs if x is not None]
    assert len(pts) == 2 * 6 and np.allclose(pts, 0.37, atol=1e-12)
    xs, ys = zero_contour([(X, Y, (X - 0.5) * (Y - 1.03))])
    pts = np.array([(x, y) for x, y in zip(xs, ys) if x is not None])
    on_lines = np.isclose(pts[:, 0], 0.5, atol=1e-9) | np.isclose(pts[:, 1], 1.03, atol=1e-9)
    assert on_lines.all() and np.isclose(pts[:, 0], 0.5).any() and np.isclose(pts[:, 1], 1.03).any()


@pytest.mark.browser
def test_the_design_page_shows_the_plan_view_and_3d_on_request(dash_duo, dash_app):
    """The Design page's mode figure: the plan-view map with its nodal-line trace by default;
    "3D" on the view menu draws the 3D surface of the same mode; "Plan view" goes back."""
    from dash.testing.wait import until

    dash_duo.driver.set_window_size(1600, 1000)
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    js = ("const g = document.querySelector('#design-mode-fig .js-plotly-plot');"
          "return g && g._fullData ? g._fullData.map(t => t.type + ':' + (t.name || '')) : null;")

    def types():
        return dash_duo.driver.execute_script(js) or []

    until(lambda: types() and types()[0].startswith("heatmap"), timeout=60, msg="no plan-view mode map")
    assert any(t.startswith("scatter:nodal line") for t in types()), types()
    title = dash_duo.driver.execute_script(
        "return document.querySelector('#design-mode-fig .js-plotly-plot').layout.title.text;")
    assert "Hz" in title
    dash_duo.find_element("#design-mode-view label:nth-child(2)").click()        # 3D
    until(lambda: types() and types()[0].startswith("surface"), timeout=30, msg="no 3D surface")
    assert dash_duo.driver.execute_script(
        "return document.querySelector('#design-mode-fig .js-plotly-plot').layout.title.text;").split("<br>")[0] \
        == title.split("<br>")[0]
    dash_duo.find_element("#design-mode-view label:nth-child(1)").click()        # back to the plan view
    until(lambda: types() and types()[0].startswith("heatmap"), timeout=30, msg="no plan view again")


def test_a_clamped_root_is_not_a_nodal_line():
    """w = y^2 (x - 0.5) on a plate clamped at y = 0 with round-off (+-1e-15) along the root:
    the only nodal line is x = 0.5; the root row, zero up to round-off, draws none."""
    from app.wing_figures.result_grid import zero_contour

    X, Y = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 2, 11))
    W = Y ** 2 * (X - 0.5 + 1e-3)
    W[0] = 1e-15 * np.where(np.arange(9) % 2, 1.0, -1.0)
    xs, ys = zero_contour([(X, Y, W)])
    pts = np.array([(x, y) for x, y in zip(xs, ys) if x is not None])
    assert len(pts) and np.allclose(pts[:, 0], 0.5 - 1e-3, atol=1e-9)
