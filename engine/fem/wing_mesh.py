"""Structured finite-element mesh of a wing design (the FE twin of the Ritz model).

``build_wing_mesh(design, element_size)`` turns a wing design file (the dict of
``engine.design.wing``) into nodes and element groups that describe *the same wing* as
``engine.structures.from_design.build_model``:

* Skins (kind ``builtup`` / ``core``): one shell surface per skin with its nodes on
  the airfoil surface, z = ``planform.surface_z(y, s, "upper"|"lower")`` at the
  node's chord fraction s and station y (untwisted, as the Ritz reference plane).
  The shell mid-surface lies *on* the airfoil surface (no offset), which is the
  Ritz model's "all layers of a skin at the surface offset".  Each element carries
  one composite layer per design layer: thickness at the element's planform
  centroid from the design's thickness law (root/tip or Legendre coefficients per
  segment, exactly as the Ritz model), fibre angle phi + theta0 + (theta1 - theta0)
  y / s from +y towards the LE (the engine's angle from +x is 90 deg + that), and a
  material frame per element: axis 1 = the fibre direction projected onto the
  element's tangent plane, axis 3 = the element normal.  Both skins keep the +z
  normal, so the layers run bottom to top in +z on both (DESIGN.md: stacks are
  listed bottom to top).  A leading or trailing edge whose depth is below 1 % of
  the chord (NACA sections; not the Box section) is closed: the upper and lower
  skins share one node there, at the mid height.
* Node lines: chordwise breaks at the LE, every spar fraction and the TE; spanwise
  breaks at the root, every rib station, every planform segment break and the tip.
  Within a bay the divisions are uniform, n = ceil(bay width / element_size) (bay
  width at the mean chord).
* Spar and rib webs: isotropic shells from the lower to the upper skin node line
  (full depth h, sharing the skin nodes), spars at constant chord fraction over the
  whole span, ribs at constant y between the front and rear spar (the Ritz
  member's extent), ``nz`` elements over the depth.
* Caps: beams along the skin node lines of every spar and rib, upper and lower, a
  rectangular section whose centroid sits half a cap thickness *inside* the skin
  surface (Ritz eq. 31: z_c = z_U - t_c / 2, z_L + t_c / 2).  The web shell already
  runs through the cap region (full depth), so the beam carries the rest of the cap:
  width (w - t_w) x t_c.  Web strip + beam = the cap w x t_c plus the web between the
  caps t_w x (h - 2 t_c) -- the Ritz section -- with the same area, first and
  second moments about z = 0 (and so the same mass); only the web's transverse
  shear area differs (t_w h instead of t_w (h - 2 t_c)).
* ``solid``: one shell on the planform plane z = 0 with the thickness at the
  element's centroid (for the linear root-to-tip law, the element mass equals the
  exact one).
* ``core``: the honeycomb as 20-node bricks (C3D20R) between the skin surfaces,
  ``nz`` bricks through the depth, sharing the skin nodes.  The skins sit on the
  outer surface, so their inner half overlaps the core's volume exactly as in the
  Ritz model (core from z_L to z_U).

Element families: ``order=2`` (default) S8R shells, B32R beams, C3D20R bricks;
``order=1`` S4, B31, C3D8I.  S8R is the one to use: CalculiX 2.20 takes *SHELL
SECTION, COMPOSITE on S8R (and S6) only, and on the Leissa cantilever square plate
S4 (expanded to C3D8I) is far less accurate (8 x 8: lambda_2 +31 %, 16 x 16: +2.9 %)
than S8R (8 x 8: all five within -0.6 %).  Node and element indices are 0-based here (the
writers add 1).  Every group records per-element data (thickness, angles, frames,
materials) and the mesh computes its own mass (``mass_breakdown``).
Root clamp: every node at y = 0.  Units: in, lbf, psi, lb/in^3 (weight density).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from engine import design as design_files
from engine.geometry.planform import Planform
from engine.geometry.substructure import Ribs, Spars
from engine.structures.from_design import segment_thickness, wing_angle_field
from engine.structures.ritz.mapping import BilinearMap
from engine.structures.wing import legendre_field

__all__ = ["ElementGroup", "WingMesh", "build_wing_mesh", "material_dict", "shape_quad", "shape_line",
           "CLOSED_EDGE_DEPTH", "FAMILIES"]

CLOSED_EDGE_DEPTH = 0.01   # LE/TE closed (skins share a node) when depth < 1 % chord
FAMILIES = {2: {"shell": "S8R", "beam": "B32R", "solid": "C3D20R"},
            1: {"shell": "S4", "beam": "B31", "solid": "C3D8I"}}


def material_dict(m) -> dict:
    """A spec Material (or dict) as the dict of engine.fem.calculix_plate._mat_lines."""
    if isinstance(m, dict):
        return dict(m)
    return {k: getattr(m, k) for k in ("E1", "E2", "G12", "nu12", "G13", "G23", "density", "name")}


# ----------------------------------------------------------------------------- shape functions
def shape_quad(nn: int, xi, eta):
    """Shape functions (npts, nn) of the 4-node bilinear or 8-node serendipity quad
    (CalculiX order: corners counter-clockwise, then mid-sides 1-2, 2-3, 3-4, 4-1)."""
    xi = np.atleast_1d(np.asarray(xi, float))
    eta = np.atleast_1d(np.asarray(eta, float))
    cx = np.array([-1, 1, 1, -1.0])
    cy = np.array([-1, -1, 1, 1.0])
    if nn == 4:
        return 0.25 * (1 + xi[:, None] * cx) * (1 + eta[:, None] * cy)
    N = np.zeros((len(xi), 8))
    for a in range(4):
        N[:, a] = 0.25 * (1 + xi * cx[a]) * (1 + eta * cy[a]) * (xi * cx[a] + eta * cy[a] - 1)
    N[:, 4] = 0.5 * (1 - xi ** 2) * (1 - eta)
    N[:, 5] = 0.5 * (1 + xi) * (1 - eta ** 2)
    N[:, 6] = 0.5 * (1 - xi ** 2) * (1 + eta)
    N[:, 7] = 0.5 * (1 - xi) * (1 - eta ** 2)
    return N


def shape_line(nn: int, t):
    t = np.atleast_1d(np.asarray(t, float))
    if nn == 2:
        return np.stack([0.5 * (1 - t), 0.5 * (1 + t)], axis=1)
    return np.stack([0.5 * t * (t - 1), 1 - t * t, 0.5 * t * (t + 1)], axis=1)


_HEX_CORNERS = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                         [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)
_HEX_MID = np.array([[0, -1, -1], [1, 0, -1], [0, 1, -1], [-1, 0, -1],
                     [0, -1, 1], [1, 0, 1], [0, 1, 1], [-1, 0, 1],
                     [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)


def shape_hex(nn: int, p):
    """Shape functions (npts, nn) of the 8-node or 20-node brick (CalculiX order)."""
    p = np.atleast_2d(np.asarray(p, float))
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    c = _HEX_CORNERS
    if nn == 8:
        return 0.125 * (1 + x[:, None] * c[:, 0]) * (1 + y[:, None] * c[:, 1]) * (1 + z[:, None] * c[:, 2])
    N = np.zeros((len(x), 20))
    for a in range(8):
        a0, a1, a2 = c[a]
        N[:, a] = 0.125 * (1 + x * a0) * (1 + y * a1) * (1 + z * a2) * (x * a0 + y * a1 + z * a2 - 2)
    for k, (a0, a1, a2) in enumerate(_HEX_MID):
        fx = (1 - x * x) if a0 == 0 else (1 + x * a0)
        fy = (1 - y * y) if a1 == 0 else (1 + y * a1)
        fz = (1 - z * z) if a2 == 0 else (1 + z * a2)
        N[:, 8 + k] = 0.25 * fx * fy * fz
    return N


def _gauss(n):
    return np.polynomial.legendre.leggauss(n)


# ----------------------------------------------------------------------------- data
@dataclass
class ElementGroup:
    """One kind of element: ``role`` in skin | web | plate | cap | core.

    conn (ne, nn) 0-based node indices.  Shells: thickness (ne, nl) in, angle (ne, nl)
    deg from +x (planform), frame1 (ne, nl, 3) material axis 1 per layer, normal
    (ne, 3), materials (nl dicts).  Beams: width, height (in, the section: height
    along n1), n1 (ne, 3) the section's 1-axis (the skin normal, +z sense), offset1 (the
    CalculiX OFFSET1: the centroid lies offset1 * height along -n1 from the node line).
    Solids: one material.
    """
    name: str
    role: str
    etype: str
    conn: np.ndarray
    materials: list
    thickness: np.ndarray | None = None
    angle: np.ndarray | None = None
    frame1: np.ndarray | None = None
    normal: np.ndarray | None = None
    width: float = 0.0
    height: float = 0.0
    n1: np.ndarray | None = None
    offset1: float = 0.0
    scale: np.ndarray | None = None      # per-element factor on the moduli and density (diagnostic)
    info: dict = field(default_factory=dict)

    @property
    def n_elements(self) -> int:
        return len(self.conn)

    @property
    def kind(self) -> str:
        return {"skin": "shell", "web": "shell", "plate": "shell", "cap": "beam", "core": "solid"}[self.role]


@dataclass
class WingMesh:
    """Nodes (N, 3) in, element groups, node sets, grid description and the load helpers."""
    nodes: np.ndarray
    groups: list
    node_sets: dict
    info: dict
    planform: Planform
    design: object                       # the validated WingDesign
    order: int = 2
    surface_elements: dict = field(default_factory=dict)   # load surface: grid -> element

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return sum(g.n_elements for g in self.groups)

    def group(self, name: str) -> ElementGroup:
        for g in self.groups:
            if g.name == name:
                return g
        raise KeyError(name)

    def counts(self) -> dict:
        by_type: dict = {}
        for g in self.groups:
            by_type[g.etype] = by_type.get(g.etype, 0) + g.n_elements
        return {"nodes": self.n_nodes, "elements": self.n_elements, "by_type": by_type,
                "by_group": {g.name: g.n_elements for g in self.groups}}

    # ------------------------------------------------------------------ geometry / mass
    def element_measure(self, g: ElementGroup, projected: bool = False) -> np.ndarray:
        """Area (shells), length (beams) or volume (solids) of every element of g (in^k).

        ``projected``: shells' areas projected on the x-y plane."""
        X = self.nodes[g.conn]                    # (ne, nn, 3)
        if projected:
            X = X.copy()
            X[..., 2] = 0.0
        nn = g.conn.shape[1]
        if g.kind == "shell":
            t, w = _gauss(3)
            T, E = np.meshgrid(t, t, indexing="ij")
            pts = np.stack([T.ravel(), E.ravel()], axis=1)
            W = np.outer(w, w).ravel()

            dNx = (shape_quad(nn, pts[:, 0] + 1e-6, pts[:, 1]) - shape_quad(nn, pts[:, 0] - 1e-6, pts[:, 1])) / 2e-6
            dNe = (shape_quad(nn, pts[:, 0], pts[:, 1] + 1e-6) - shape_quad(nn, pts[:, 0], pts[:, 1] - 1e-6)) / 2e-6
            a = np.einsum("pn,enk->epk", dNx, X)
            b = np.einsum("pn,enk->epk", dNe, X)
            return (np.linalg.norm(np.cross(a, b), axis=2) * W).sum(1)
        if g.kind == "beam":
            t, w = _gauss(4)
            dN = (shape_line(nn, t + 1e-6) - shape_line(nn, t - 1e-6)) / 2e-6
            a = np.einsum("pn,enk->epk", dN, X)
            return (np.linalg.norm(a, axis=2) * w).sum(1)
        t, w = _gauss(3)
        P = np.array(np.meshgrid(t, t, t, indexing="ij")).reshape(3, -1).T
        W = np.einsum("i,j,k->ijk", w, w, w).ravel()
        J = []
        for k in range(3):
            dp = np.zeros(3)
            dp[k] = 1e-6
            dN = (shape_hex(nn, P + dp) - shape_hex(nn, P - dp)) / 2e-6
            J.append(np.einsum("pn,enk->epk", dN, X))
        J = np.stack(J, axis=3)                    # (ne, npts, 3, 3)
        return (np.abs(np.linalg.det(J)) * W).sum(1)

    def element_weight(self, g: ElementGroup, projected: bool = False) -> np.ndarray:
        """Weight (lb) of every element of g (volume x weight density)."""
        m = self.element_measure(g, projected)
        if g.kind == "shell":
            rho_t = sum(g.thickness[:, k] * g.materials[k]["density"] for k in range(len(g.materials)))
            return m * rho_t * (1.0 if g.scale is None else g.scale)
        if g.kind == "beam":
            return m * g.width * g.height * g.materials[0]["density"]
        return m * g.materials[0]["density"]

    def mass_breakdown(self) -> dict:
        """Weight (lb) by component (skins, spars, ribs, core, solid, total) -- the
        FE counterpart of engine.structures.weight.weight_breakdown -- plus the skins' weight
        with their planform-projected area (the Ritz model integrates over the
        planform) for the diagnosis of a difference."""
        out = {"skins": 0.0, "spars": 0.0, "ribs": 0.0, "core": 0.0, "solid": 0.0,
               "skins_projected": 0.0, "groups": {}}
        key = {"skin": "skins", "plate": "solid", "core": "core"}
        for g in self.groups:
            wgt = float(self.element_weight(g).sum())
            out["groups"][g.name] = wgt
            if g.role in key:
                out[key[g.role]] += wgt
            else:
                out["spars" if g.name.startswith("spar") else "ribs"] += wgt
            if g.role == "skin":
                out["skins_projected"] += float(self.element_weight(g, projected=True).sum())
        out["total"] = out["skins"] + out["spars"] + out["ribs"] + out["core"] + out["solid"]
        return out

    # ------------------------------------------------------------------ loads
    def pressure_forces(self, p: float) -> np.ndarray:
        """Nodal z forces (N,) lbf of a uniform pressure p (psi, +z) on the planform:
        consistent loads int p N_a dA over each load-surface element's x-y projection
        (3 x 3 Gauss; for S8R the corners take negative shares, as they should)."""
        F = np.zeros(self.n_nodes)
        g = self.group(self.info["load_surface"])
        nn = g.conn.shape[1]
        t, w = _gauss(3)
        T, E = np.meshgrid(t, t, indexing="ij")
        xi, eta = T.ravel(), E.ravel()
        W = np.outer(w, w).ravel()
        N = shape_quad(nn, xi, eta)
        h = 1e-6
        dNx = (shape_quad(nn, xi + h, eta) - shape_quad(nn, xi - h, eta)) / (2 * h)
        dNe = (shape_quad(nn, xi, eta + h) - shape_quad(nn, xi, eta - h)) / (2 * h)
        XY = self.nodes[g.conn][..., :2]
        a = np.einsum("pn,enk->epk", dNx, XY)
        b = np.einsum("pn,enk->epk", dNe, XY)
        det = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]           # (ne, npts)
        fe = p * np.einsum("pn,ep,p->en", N, det, W)
        np.add.at(F, g.conn.ravel(), fe.ravel())
        return F

    def point_forces(self, x, y, fz) -> np.ndarray:
        """Nodal z forces distributing point forces fz (lbf) at planform points (x, y)
        with the shape functions of the load-surface element holding each point."""
        F = np.zeros(self.n_nodes)
        g = self.group(self.info["load_surface"])
        nn = g.conn.shape[1]
        sg, yg = self.info["s_corner"], self.info["y_corner"]
        x = np.atleast_1d(np.asarray(x, float))
        y = np.atleast_1d(np.asarray(y, float))
        fz = np.broadcast_to(np.asarray(fz, float), x.shape)
        pf = self.planform
        for xk, yk, fk in zip(x, y, fz):
            s = float(pf.chord_fraction(np.array([xk]), np.array([yk]))[0])
            if not (-1e-9 <= s <= 1 + 1e-9) or not (-1e-9 <= yk <= pf.semispan * (1 + 1e-12)):
                raise ValueError(f"point ({xk:g}, {yk:g}) in is outside the wing planform")
            i = int(np.clip(np.searchsorted(sg, s, side="right") - 1, 0, len(sg) - 2))
            j = int(np.clip(np.searchsorted(yg, yk, side="right") - 1, 0, len(yg) - 2))
            e = self.surface_elements[(i, j)]
            xi = 2 * (s - sg[i]) / (sg[i + 1] - sg[i]) - 1
            eta = 2 * (yk - yg[j]) / (yg[j + 1] - yg[j]) - 1
            np.add.at(F, g.conn[e], fk * shape_quad(nn, [xi], [eta])[0])
        return F

    def tip_torque_forces(self, T: float) -> np.ndarray:
        """+T/c at the tip LE node(s), -T/c at the tip TE node(s) (z); an open edge's
        share is split between its upper and lower node."""
        F = np.zeros(self.n_nodes)
        c = float(self.planform.chord(np.array([self.planform.semispan]))[0])
        for name, sgn in (("TIP_LE", 1.0), ("TIP_TE", -1.0)):
            nodes = self.node_sets[name]
            F[nodes] += sgn * T / c / len(nodes)
        return F

    def load_case_forces(self, case) -> np.ndarray:
        """Nodal z forces (N,) of an engine.design.wing.LoadCase."""
        F = np.zeros(self.n_nodes)
        if case.pressure:
            F += self.pressure_forces(case.pressure)
        if case.tip_torque:
            F += self.tip_torque_forces(case.tip_torque)
        if case.point_forces:
            p = np.array(case.point_forces, float)
            F += self.point_forces(p[:, 0], p[:, 1], p[:, 2])
        if case.pressure_points:
            p = np.array(case.pressure_points, float)
            F += self.point_forces(p[:, 0], p[:, 1], p[:, 2] * p[:, 3])
        if case.point_moments:
            raise NotImplementedError("point_moments are not modelled in the FE twin (use force couples)")
        return F


# ----------------------------------------------------------------------------- builder
def _divisions(breaks, widths, h):
    """Node parameters with the given break points, ceil(width / h) uniform divisions."""
    out = [breaks[0]]
    ndiv = []
    for a, b, wdt in zip(breaks[:-1], breaks[1:], widths):
        n = max(1, int(math.ceil(wdt / h - 1e-9)))
        ndiv.append(n)
        out += list(a + (b - a) * np.arange(1, n + 1) / n)
    return np.array(out), ndiv


def _unique_sorted(v, tol):
    v = np.sort(np.asarray(v, float))
    keep = [v[0]]
    for x in v[1:]:
        if x - keep[-1] > tol:
            keep.append(x)
    return np.array(keep)


def build_wing_mesh(design, element_size: float, order: int = 2, nz: int | None = None,
                    skin_thickness: str = "design") -> WingMesh:
    """The structured FE mesh of a wing design dict (or WingDesign).

    ``element_size`` (in): nominal element edge; ``order`` 2 (S8R/B32R/C3D20R) or 1
    (S4/B31/C3D8I; CalculiX takes composite sections on S8R only, so order 1 suits
    the solid plate); ``nz`` elements through the depth of webs and core (default
    max(2, ceil(mean member depth / element_size)) for webs, max(2, ceil(max depth /
    element_size)) for a core).

    ``skin_thickness``: "design" (default; the layer thickness of the design, normal
    to the curved skin, so a skin weighs thickness x its true surface area) or
    "planform" (a diagnostic: every skin element's moduli and density scaled by its
    planform-projected area / true area -- ``ElementGroup.scale`` -- so that mass and
    membrane stiffness per unit *planform* area equal the Ritz model's, which
    integrates the skins over the planform and so leaves out the airfoil's surface
    slope; the thickness is left alone because a thickness jump between neighbouring
    shells turns every CalculiX node into a knot).
    """
    if skin_thickness not in ("design", "planform"):
        raise ValueError(f"skin_thickness must be 'design' or 'planform', got {skin_thickness!r}")
    if order not in FAMILIES:
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    if not element_size > 0:
        raise ValueError(f"element_size must be > 0 (in), got {element_size!r}")
    d = design if not isinstance(design, dict) else design_files.from_dict(design)
    if getattr(d, "kind", None) != "wing":
        raise ValueError("build_wing_mesh needs a wing design (kind 'wing')")
    fam = FAMILIES[order]
    pf = Planform.from_dict(d.planform)
    st = d.structure
    S = pf.semispan
    h = float(element_size)
    c_mean = pf.area / S

    # --- chordwise and spanwise corner-node parameters
    spars = Spars(st.spars.count, st.spars.positions).fractions if (st.spars is not None and st.spars.count) else np.array([])
    ribs_y = (Ribs(st.ribs.count, st.ribs.positions).fractions * S) if (st.ribs is not None and st.ribs.count) else np.array([])
    if st.kind == "solid":
        spars, ribs_y = np.array([]), np.array([])
    sb = _unique_sorted(np.concatenate([[0.0, 1.0], spars]), 1e-9)
    s_corner, _ = _divisions(sb, np.diff(sb) * c_mean, h)
    yb = _unique_sorted(np.concatenate([[0.0, S], ribs_y, pf.breaks]), 1e-9 * S)
    y_corner, _ = _divisions(yb, np.diff(yb), h)
    # full node grid (quadratic: with mid-points)
    if order == 2:
        s_all = np.empty(2 * len(s_corner) - 1)
        s_all[0::2] = s_corner
        s_all[1::2] = 0.5 * (s_corner[:-1] + s_corner[1:])
        y_all = np.empty(2 * len(y_corner) - 1)
        y_all[0::2] = y_corner
        y_all[1::2] = 0.5 * (y_corner[:-1] + y_corner[1:])
    else:
        s_all, y_all = s_corner.copy(), y_corner.copy()
    step = order                      # index step between element corners
    ni, nj = len(s_all), len(y_all)

    def idx_of(vals, grid, tol):
        return [int(np.argmin(np.abs(grid - v))) for v in vals if np.min(np.abs(grid - v)) < tol]

    i_spar = idx_of(spars, s_all, 1e-9)
    j_rib = idx_of(ribs_y, y_all, 1e-9 * S)

    # surfaces at every grid point
    Y, Sg = np.meshgrid(y_all, s_all, indexing="ij")        # (nj, ni)
    X = pf.x_le(Y) + Sg * pf.chord(Y)
    if st.kind == "solid":
        ZU = ZL = np.zeros_like(X)
    else:
        ZU = pf.surface_z(Y, Sg, "upper")
        ZL = pf.surface_z(Y, Sg, "lower")
    chord = pf.chord(y_all)
    closed_le = bool(np.all((ZU[:, 0] - ZL[:, 0]) < CLOSED_EDGE_DEPTH * chord)) and st.kind != "solid"
    closed_te = bool(np.all((ZU[:, -1] - ZL[:, -1]) < CLOSED_EDGE_DEPTH * chord)) and st.kind != "solid"
    for col, closed in ((0, closed_le), (-1, closed_te)):
        if closed:
            m = 0.5 * (ZU[:, col] + ZL[:, col])
            ZU[:, col] = m
            ZL[:, col] = m

    nodes: list = []
    keymap: dict = {}

    def node(key):
        surf, i, j = key[0], key[1], key[2]
        if surf == "l" and ((i == 0 and closed_le) or (i == ni - 1 and closed_te)):
            key = ("u", i, j)
            surf = "u"
        n = keymap.get(key)
        if n is not None:
            return n
        if surf == "u":
            z = ZU[j, i]
        elif surf == "l":
            z = ZL[j, i]
        elif surf == "m":
            z = 0.0
        else:                                   # ("v", i, j, k, K): interior of a web/core column
            k, K = key[3], key[4]
            z = ZL[j, i] + (ZU[j, i] - ZL[j, i]) * k / K
        n = len(nodes)
        nodes.append((X[j, i], Y[j, i], z))
        keymap[key] = n
        return n

    def col_node(i, j, k, K):
        if k == 0:
            return node(("l", i, j))
        if k == K:
            return node(("u", i, j))
        return node(("v", i, j, k, K))

    def quad(fn, a0, b0):
        """Element node list from a grid function fn(a, b) with corners (a0, b0)."""
        s = step
        if order == 2:
            pts = [(a0, b0), (a0 + 2, b0), (a0 + 2, b0 + 2), (a0, b0 + 2),
                   (a0 + 1, b0), (a0 + 2, b0 + 1), (a0 + 1, b0 + 2), (a0, b0 + 1)]
        else:
            pts = [(a0, b0), (a0 + s, b0), (a0 + s, b0 + s), (a0, b0 + s)]
        return [fn(a, b) for a, b in pts]

    groups: list = []
    segs = pf.segments
    maps = [BilinearMap(np.asarray(sg.corners(), float)) for sg in segs]

    def seg_locate(xc, yc):
        k = pf.segment_index(np.clip(yc, 0, S))
        xi = np.zeros(len(xc))
        eta = np.zeros(len(xc))
        for s_ in range(len(segs)):
            m = k == s_
            if np.any(m):
                a, b = maps[s_].inverse(xc[m], yc[m])
                xi[m], eta[m] = a, b
        return k, xi, eta

    def thickness_at(coeffs, xc, yc):
        k, xi, eta = seg_locate(xc, yc)
        t = np.zeros(len(xc))
        for s_ in range(len(segs)):
            m = k == s_
            if np.any(m):
                t[m] = legendre_field(coeffs[s_], xi[m], eta[m])
        return t

    def centroid_xy(conn):
        P = np.asarray(nodes)[conn][:, :4, :2]
        x, y = P[..., 0], P[..., 1]
        xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
        cr = x * yn - xn * y
        a = 0.5 * cr.sum(1)
        return ((x + xn) * cr).sum(1) / (6 * a), ((y + yn) * cr).sum(1) / (6 * a)

    def normals(conn):
        P = np.asarray(nodes)[conn][:, :4, :]
        n = np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def project(vec, nrm):
        v = vec - np.sum(vec * nrm, axis=-1, keepdims=True) * nrm
        return v / np.linalg.norm(v, axis=-1, keepdims=True)

    surface_elements: dict = {}
    nc_el = (ni - 1) // step
    ns_el = (nj - 1) // step

    # --- skins or the solid plate
    if st.kind == "solid":
        conn = []
        for ej in range(ns_el):
            for ei in range(nc_el):
                surface_elements[(ei, ej)] = len(conn)
                conn.append(quad(lambda a, b: node(("m", a, b)), ei * step, ej * step))
        conn = np.asarray(conn, int)
        xc, yc = centroid_xy(conn)
        t = thickness_at(segment_thickness(st.solid_thickness, len(segs), pf), xc, yc)
        nrm = normals(conn)
        mat = material_dict(st.solid_material)
        groups.append(ElementGroup("plate", "plate", fam["shell"], conn, [mat], thickness=t[:, None],
                                   angle=np.zeros((len(conn), 1)),
                                   frame1=project(np.broadcast_to([1.0, 0, 0], (len(conn), 1, 3)), nrm[:, None, :]),
                                   normal=nrm))
        load_surface = "plate"
    else:
        for surf, skin, gname in (("u", st.upper, "skin_upper"), ("l", st.lower, "skin_lower")):
            conn = []
            for ej in range(ns_el):
                for ei in range(nc_el):
                    if surf == "u":
                        surface_elements[(ei, ej)] = len(conn)
                    conn.append(quad(lambda a, b, _s=surf: node((_s, a, b)), ei * step, ej * step))
            conn = np.asarray(conn, int)
            xc, yc = centroid_xy(conn)
            nrm = normals(conn)
            th, an, fr, mats = [], [], [], []
            for ly in skin.layers:
                th0 = skin.theta0 if ly.theta0 is None else ly.theta0
                th1 = skin.theta1 if ly.theta1 is None else ly.theta1
                ang = wing_angle_field(th0, th1, ly.phi, S)(xc, yc)          # deg from +x
                th.append(thickness_at(segment_thickness(ly.thickness, len(segs), pf), xc, yc))
                an.append(ang)
                r = np.radians(ang)
                fr.append(project(np.stack([np.cos(r), np.sin(r), np.zeros_like(r)], axis=1), nrm))
                mats.append(material_dict(ly.material or st.skin_material))
            groups.append(ElementGroup(gname, "skin", fam["shell"], conn, mats, thickness=np.stack(th, 1),
                                       angle=np.stack(an, 1), frame1=np.stack(fr, 1), normal=nrm))
        load_surface = "skin_upper"

    # --- depth divisions
    if st.kind != "solid":
        depth = ZU - ZL
        mem_depth = [depth[:, i] for i in i_spar] + [depth[j, :] for j in j_rib]
        if nz is None:
            nz_web = max(2, int(math.ceil(np.mean(np.concatenate(mem_depth)) / h - 1e-9))) if mem_depth else 2
            nz_core = max(2, int(math.ceil(depth.max() / h - 1e-9)))
        else:
            nz_web = nz_core = int(nz)
        if st.kind == "core":
            nz_web = nz_core            # webs and core share the column nodes
    else:
        nz_web = nz_core = 0
    K_web = nz_web * step

    # --- spars and ribs
    box = (0, ni - 1)
    if len(i_spar) > 1:
        box = (min(i_spar), max(i_spar))
    members = []
    if st.kind != "solid" and st.spars is not None and st.spars.count:
        members.append(("spar", st.spars, [("i", i) for i in i_spar]))
    if st.kind != "solid" and st.ribs is not None and st.ribs.count:
        members.append(("rib", st.ribs, [("j", j) for j in j_rib]))
    for kind, mspec, lines in members:
        mat = material_dict(mspec.material)
        web_conn, cap_conn = [], {"upper": [], "lower": []}
        for _, L in lines:
            if kind == "spar":
                along = range(0, nj - 1, step)
                def fn_web(a, k, _i=L):
                    return col_node(_i, a, k, K_web)
                def fn_cap(a, surf, _i=L):
                    return node((surf, _i, a))
            else:
                along = range(box[0], box[1], step)
                def fn_web(a, k, _j=L):
                    return col_node(a, _j, k, K_web)
                def fn_cap(a, surf, _j=L):
                    return node((surf, a, _j))
            for a0 in along:
                for k0 in range(0, K_web, step):
                    web_conn.append(quad(fn_web, a0, k0))
                for surf, key in (("u", "upper"), ("l", "lower")):
                    cap_conn[key].append([fn_cap(a0 + q, surf) for q in range(0, step + 1)]
                                         if order == 2 else [fn_cap(a0, surf), fn_cap(a0 + 1, surf)])
        if web_conn and mspec.web_thickness > 0:
            wc = np.asarray(web_conn, int)
            nrm = normals(wc)
            P = np.asarray(nodes)[wc]
            tang = P[:, 1] - P[:, 0]
            groups.append(ElementGroup(f"{kind}_web", "web", fam["shell"], wc, [mat],
                                       thickness=np.full((len(wc), 1), mspec.web_thickness),
                                       angle=np.zeros((len(wc), 1)),
                                       frame1=project(tang, nrm)[:, None, :], normal=nrm))
        width = mspec.cap_width - (mspec.web_thickness if web_conn else 0.0)
        if width > 0:
            for key in ("upper", "lower"):
                cc = np.asarray(cap_conn[key], int)
                P = np.asarray(nodes)[cc]
                tang = P[:, -1] - P[:, 0]
                tang /= np.linalg.norm(tang, axis=1, keepdims=True)
                # the section's 1-axis: the skin's upward (+z side) surface normal at the cap,
                # made normal to the beam axis -- the same sense as the skin shells' normals
                # (CalculiX 2.20 expands a composite shell wrongly at a knot with a beam whose
                # 1-axis opposes the shell normal: nonpositive Jacobians).  The centroid lies
                # offset1 * height along -n1: inside the upper skin for +0.5, inside the
                # lower skin for -0.5.
                n_up = _surface_normal_along(pf, P[:, P.shape[1] // 2], key)
                n1 = n_up - np.sum(n_up * tang, axis=1, keepdims=True) * tang
                n1 /= np.linalg.norm(n1, axis=1, keepdims=True)
                groups.append(ElementGroup(f"{kind}_cap_{key}", "cap", fam["beam"], cc, [mat],
                                           width=width, height=mspec.cap_thickness, n1=n1,
                                           offset1=0.5 if key == "upper" else -0.5,
                                           info={"cap_width": mspec.cap_width,
                                                 "web_strip": mspec.cap_width - width}))

    # --- core
    if st.kind == "core":
        cmat = material_dict(st.core)
        cconn = []
        K = nz_core * step
        for ej in range(ns_el):
            for ei in range(nc_el):
                for ek in range(nz_core):
                    i0, j0, k0 = ei * step, ej * step, ek * step
                    def cn(a, b, c):
                        return col_node(a, b, c, K)
                    if order == 2:
                        bot = [(i0, j0), (i0 + 2, j0), (i0 + 2, j0 + 2), (i0, j0 + 2)]
                        mid = [(i0 + 1, j0), (i0 + 2, j0 + 1), (i0 + 1, j0 + 2), (i0, j0 + 1)]
                        el = ([cn(a, b, k0) for a, b in bot] + [cn(a, b, k0 + 2) for a, b in bot]
                              + [cn(a, b, k0) for a, b in mid] + [cn(a, b, k0 + 2) for a, b in mid]
                              + [cn(a, b, k0 + 1) for a, b in bot])
                    else:
                        bot = [(i0, j0), (i0 + 1, j0), (i0 + 1, j0 + 1), (i0, j0 + 1)]
                        el = [cn(a, b, k0) for a, b in bot] + [cn(a, b, k0 + 1) for a, b in bot]
                    cconn.append(el)
        groups.append(ElementGroup("core", "core", fam["solid"], np.asarray(cconn, int), [cmat]))

    P = np.asarray(nodes, float)
    if skin_thickness == "planform":
        # scale moduli and density (not the thickness: a thickness jump between
        # neighbouring elements makes every CalculiX node a knot)
        tmp = WingMesh(P, groups, {}, {}, pf, d, order)
        for g in groups:
            if g.role == "skin":
                g.scale = tmp.element_measure(g, projected=True) / tmp.element_measure(g)
    node_sets = _node_sets(P, keymap, ni, nj, step, closed_le, closed_te, st.kind)
    if len(i_spar) >= 2:                 # tip nodes of the front and rear spars (upper skin)
        node_sets["TIP_FRONT_SPAR"] = np.array([keymap[("u", min(i_spar), nj - 1)]])
        node_sets["TIP_REAR_SPAR"] = np.array([keymap[("u", max(i_spar), nj - 1)]])
    info = {"element_size": h, "order": order, "families": fam, "kind": st.kind,
            "s_corner": s_corner, "y_corner": y_corner, "n_chord": nc_el, "n_span": ns_el,
            "nz_web": nz_web, "nz_core": nz_core if st.kind == "core" else 0,
            "closed_le": closed_le, "closed_te": closed_te, "spar_fractions": spars.tolist(),
            "rib_stations": ribs_y.tolist(), "load_surface": load_surface, "mean_chord": c_mean,
            "skin_thickness": skin_thickness}
    return WingMesh(P, groups, node_sets, info, pf, d, order, surface_elements)


def _surface_normal_along(pf: Planform, pts: np.ndarray, which: str) -> np.ndarray:
    """Unit normals, +z sense, of the ``which`` ("upper" | "lower") airfoil surface at
    points (x, y, z) (in)."""
    x, y = pts[:, 0], pts[:, 1]
    h = 1e-4
    c = pf.chord(y)

    def z(xx, yy):
        yy = np.clip(yy, 0, pf.semispan)
        return pf.surface_z(yy, np.clip(pf.chord_fraction(xx, yy), 0, 1), which)
    dzdx = (z(x + h * c, y) - z(x - h * c, y)) / (2 * h * c)
    yp, ym = np.minimum(y + h * c, pf.semispan), np.maximum(y - h * c, 0)
    dzdy = (z(x, yp) - z(x, ym)) / (yp - ym)
    n = np.stack([-dzdx, -dzdy, np.ones_like(x)], axis=1)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _node_sets(P, keymap, ni, nj, step, closed_le, closed_te, kind):
    surf = "m" if kind == "solid" else "u"
    root = np.flatnonzero(np.abs(P[:, 1]) < 1e-9 * max(1.0, np.abs(P[:, 1]).max()))
    j_tip = nj - 1

    def get(k):
        return keymap[k]
    sets = {"ROOT": root}
    le = [get((surf, 0, j)) for j in range(0, nj, step)]
    te = [get((surf, ni - 1, j)) for j in range(0, nj, step)]
    sets["LE_LINE"] = np.array(le)
    sets["TE_LINE"] = np.array(te)
    sets["TIP_LE"] = np.array(sorted({get((surf, 0, j_tip))} | ({get(("l", 0, j_tip))} if (surf == "u" and not closed_le) else set())))
    sets["TIP_TE"] = np.array(sorted({get((surf, ni - 1, j_tip))} | ({get(("l", ni - 1, j_tip))} if (surf == "u" and not closed_te) else set())))
    sets["UPPER"] = np.array(sorted(v for k, v in keymap.items() if k[0] == surf and k[1] % step == 0 and k[2] % step == 0))
    if surf == "u":                      # the lower skin's corner nodes (section distortion)
        sets["LOWER"] = np.array(sorted(keymap[("u" if (i == 0 and closed_le) or (i == ni - 1 and closed_te) else "l", i, j)]
                                        for i in range(0, ni, step) for j in range(0, nj, step)))
    if surf == "u" and not closed_le:
        sets["LE_LINE_LOWER"] = np.array([get(("l", 0, j)) for j in range(0, nj, step)])
    if surf == "u" and not closed_te:
        sets["TE_LINE_LOWER"] = np.array([get(("l", ni - 1, j)) for j in range(0, nj, step)])
    return sets
