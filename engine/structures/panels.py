"""Skin panels of the wing: geometry, laminate and loads from the wing solution, and
their Ritz buckling, all panels batched.

Each skin (upper, lower) is cut into quadrilaterals by the spar and rib lines
(`engine.geometry.substructure.skin_panels`).  For every panel:

* laminate: the skin's layers at the panel centroid (thickness t_k and fibre angle of
  each layer), A = sum Qbar_k t_k, transverse shear S = 5/6 sum Qbar_s,k t_k and
  D = sum Qbar_k W_k(t) with the bending weights of a stacking (`engine.structures.
  stacking`): *smeared* by default, D = A h^2 / 12 with h = sum t_k (the layers' material
  spread through the thickness; the equivalent plate does not know a stacking
  sequence), or a repeated symmetric sub-laminate; B = 0;
* load: the skin's membrane resultants N = sum_k Qbar_k t_k (eps0 + z_s kappa) of the
  wing solution, averaged over the panel (area-weighted Gauss points), in wing axes
  (x aft, y outboard) — the panel is analysed in the same axes;
* buckling: (K + lambda G(N)) phi = 0 of the flat panel with the Ritz plate basis, edges
  simply supported (w = 0) by default or clamped, under the uniform N (a homogeneous
  panel under uniform edge load has a uniform pre-buckling field: no in-plane solve).

Batching: a panel's bending stiffness is linear in its six D_ij and three S_ij, so
the distinct Gram blocks int op_a^T op_b dA of its strain operators (`PanelUnits`:
nine of them make up all nine unit matrices and the three of G) are computed once per
geometry, for all panels in one batched product each; a design change only recombines
them.  The
condensation onto w and the generalised eigenproblems of all panels run as stacked
numpy LAPACK calls.  The buckling margin is lambda - 1 (g = 1 - lambda <= 0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.substructure import skin_panels
from .laminate import SHEAR_CORRECTION
from .materials import qbar, qbar_shear
from .ritz.assembly import DX, DY, VAL, RitzSpace
from .ritz.boundary import EDGE_FIELDS, RowBuilder, edge_rows
from .ritz.quadrature import gauss_2d
from .stacking import bending_weights
from .wing import legendre_field

# bending-part unit "constitutive" components: (row, col) entries of the 8x8 matrix
_D_COMPONENTS = [(3, 3), (3, 4), (4, 4), (3, 5), (4, 5), (5, 5)]   # D11 D12 D22 D16 D26 D66
_S_COMPONENTS = [(6, 6), (6, 7), (7, 7)]                           # S44 S45 S55


@dataclass
class PanelGeometry:
    surface: str
    corners: np.ndarray
    i: int
    j: int
    area: float
    centroid: np.ndarray


class PanelSet:
    """All skin panels of one wing geometry with their precomputed unit matrices."""

    def __init__(self, panels: list[PanelGeometry], order: int = 8, bc: str = "SSSS", n_avg: int = 4):
        self.panels = panels
        self.order = order
        self.bc = bc.upper()
        self.n_avg = n_avg
        nb = order * order
        self.nb = nb
        self.units = PanelUnits(panels, order, self.bc)
        self.nw = self.units.nw
        # averaging points in each panel (natural Gauss points, area weights)
        xi, eta, w = gauss_2d(n_avg)
        self.avg_xy = []
        self.avg_w = []
        for p in panels:
            sp = RitzSpace(p.corners, 2, quad_order=n_avg)
            qf = sp.points(xi, eta, weights=w)
            self.avg_xy.append((qf.x, qf.y))
            self.avg_w.append(qf.weight / qf.weight.sum())

    def __len__(self):
        return len(self.panels)

    def subset(self, idx) -> "PanelSet":
        """The panels `idx` of this set (their unit matrices sliced, not recomputed);
        cached per index set."""
        idx = np.asarray(idx, int)
        key = tuple(idx.tolist())
        cache = self.__dict__.setdefault("_subsets", {})
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            sub = object.__new__(PanelSet)
            sub.__dict__.update({k: v for k, v in self.__dict__.items() if k != "_subsets"})
            sub.panels = [self.panels[i] for i in idx]
            sub.units = self.units.subset(idx)
            sub.avg_xy = [self.avg_xy[i] for i in idx]
            sub.avg_w = [self.avg_w[i] for i in idx]
            cache[key] = sub
        return cache[key]

    def buckling(self, D: np.ndarray, S: np.ndarray, N: np.ndarray, n: int = 1) -> np.ndarray:
        """Lowest positive buckling factors (npanels, n); inf where the panel cannot buckle.

        D (np, 3, 3), S (np, 2, 2) panel stiffness; N (np, 3) = (Nx, Ny, Nxy) lbf/in.
        """
        return self._solve(D, S, N, n, vectors=False)

    def buckling_sensitivity(self, D: np.ndarray, S: np.ndarray, N: np.ndarray):
        """Lowest factor lambda (np,) and its exact derivatives with respect to the nine
        stiffness components (D11 D12 D22 D16 D26 D66 S44 S45 S55), (np, 9), and to
        (Nx, Ny, Nxy), (np, 3).

        With psi the full buckling mode (w and the condensed rotations) of
        (K + lambda G) psi = 0: d lambda / dc = -psi^T (dK/dc) psi / psi^T G psi and
        d lambda / dN_c = -lambda psi^T G_c psi / psi^T G psi (simple eigenvalue; panels
        that cannot buckle get lambda = inf and zero derivatives)."""
        lam, psi = self._solve(D, S, N, 1, vectors=True)
        gc = self.units.geometric_quadratic(psi)                              # psi^T G_c psi
        den = np.einsum("pc,pc->p", N, gc)                                    # psi^T G psi (< 0)
        kc = self.units.stiffness_quadratic(psi)                              # psi^T K_c psi
        ok = np.isfinite(lam) & (den < 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            dk = np.where(ok[:, None], -kc / den[:, None], 0.0)
            dn = np.where(ok[:, None], -lam[:, None] * gc / den[:, None], 0.0)
        return lam, dk, dn

    def _solve(self, D, S, N, n, vectors):
        coef = np.stack([D[:, 0, 0], D[:, 0, 1], D[:, 1, 1], D[:, 0, 2], D[:, 1, 2], D[:, 2, 2],
                         S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]], axis=1)
        K = self.units.stiffness(coef)
        nw = self.nw
        Kaa, Kao, Koo = K[:, :nw, :nw], K[:, :nw, nw:], K[:, nw:, nw:]
        X = np.linalg.solve(Koo, np.swapaxes(Kao, 1, 2))             # Koo^-1 Koa
        Sw = Kaa - Kao @ X
        Sw = 0.5 * (Sw + np.swapaxes(Sw, 1, 2))
        L = np.linalg.cholesky(Sw)
        Gm = -self.units.geometric(N)
        Y = np.linalg.solve(L, Gm)
        Amat = np.linalg.solve(L, np.swapaxes(Y, 1, 2))               # L^-1 (-G) L^-T
        Amat = 0.5 * (Amat + np.swapaxes(Amat, 1, 2))
        if not vectors:
            mu = np.linalg.eigvalsh(Amat)                             # ascending
        else:
            mu, Y = np.linalg.eigh(Amat)
        mu = mu[:, ::-1][:, :n]                                        # largest mu first
        with np.errstate(divide="ignore"):
            lam = np.where(mu > 1e-12 * np.abs(mu).max(initial=1e-300), 1.0 / mu, np.inf)
        if not vectors:
            return lam
        # the mode of the largest mu: phi = L^-T y on w, the rotations from the condensation
        phi = np.linalg.solve(np.swapaxes(L, 1, 2), Y[:, :, -1:])[:, :, 0]   # (np, nw)
        psi = np.concatenate([phi, -np.einsum("pij,pj->pi", X, phi)], axis=1)
        return lam[:, 0], psi


def _bending_null_space(corners, order: int, bc: str):
    """Null-space blocks (T_w, T_phix, T_phiy) of the edge conditions.  The edge rows
    sample the Legendre basis at natural coordinates along each edge, so the blocks do
    not depend on the panel's shape: one set serves every panel."""
    sp = RitzSpace(corners, order, quad_order=order + 4)
    rb = RowBuilder(sp)
    for k, b in enumerate(bc):
        for f in EDGE_FIELDS[b]:
            rb.add(f, edge_rows(sp, k))
    cons = rb.build()
    return cons.blocks[1], cons.blocks[2], cons.blocks[3]


class PanelUnits:
    """The bending and geometric stiffness of every panel as linear functions of its
    stiffness components and resultants, kept as the few distinct Gram blocks that
    make them up (a full unit matrix per component would be mostly zeros).

    Reduced bending DOF q = [w | phi_x | phi_y] (edge conditions by the null space).
    With the strain operators on them at the quadrature points, kx = phi_x,x,
    ky = phi_y,y, kxy = phi_x,y + phi_y,x, g_yz = w,y + phi_y, g_xz = w,x + phi_x
    (`engine.structures.ritz.assembly.STRAIN_TERMS`), the unit matrix of component (r, c) of
    D11 D12 D22 D16 D26 D66 S44 S45 S55 is K_rc = int E_r^T E_c + E_c^T E_r dA (once for
    r = c), and G_Nx = int w,x^T w,x dA, G_Ny = int w,y^T w,y dA,
    G_Nxy = int w,x^T w,y + w,y^T w,x dA on the w block.  All panels share the basis
    and the null space; only the map differs, so each Gram block int op_a^T op_b dA is
    one batched product over the panels."""

    COMPONENTS = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2), (3, 3), (3, 4), (4, 4))

    def __init__(self, panels, order: int, bc: str):
        Tw, Tx, Ty = _bending_null_space(panels[0].corners, order, bc)
        nw, nx_, ny_ = Tw.shape[1], Tx.shape[1], Ty.shape[1]
        self.nw, self.n = nw, nw + nx_ + ny_
        G0, GX, GY, WT = [], [], [], []
        for p in panels:
            qf = RitzSpace(p.corners, order, quad_order=order + 4).quad
            G0.append(qf.G[VAL])
            GX.append(qf.G[DX])
            GY.append(qf.G[DY])
            WT.append(qf.weight)
        G0, GX, GY, WT = (np.array(a) for a in (G0, GX, GY, WT))        # (np, npts, nb), (np, npts)
        self.npanels = WT.shape[0]
        w, px, py = slice(0, nw), slice(nw, nw + nx_), slice(nw + nx_, self.n)
        ops = {"wx": GX @ Tw, "wy": GY @ Tw,
               "xx": GX @ Tx, "xy": GY @ Tx, "x0": G0 @ Tx,                 # phi_x,x  phi_x,y  phi_x
               "yx": GX @ Ty, "yy": GY @ Ty, "y0": G0 @ Ty}                 # phi_y,x  phi_y,y  phi_y
        # phi_x and phi_y carry the same edge conditions (EDGE_FIELDS): the same operators
        same = Tx.shape == Ty.shape and np.allclose(Tx, Ty)
        self._alias = {"yx": "xx", "yy": "xy", "y0": "x0"} if same else {}
        strains = [[(px, "xx")],                          # kx
                   [(py, "yy")],                          # ky
                   [(px, "xy"), (py, "yx")],              # kxy
                   [(w, "wy"), (py, "y0")],               # g_yz
                   [(w, "wx"), (px, "x0")]]               # g_xz
        Wt = WT[..., None]
        self.grams: dict = {}

        def key(a, b):
            a, b = self._alias.get(a, a), self._alias.get(b, b)
            if (a, b) not in self.grams and (b, a) not in self.grams:
                self.grams[(a, b)] = np.swapaxes(ops[a] * Wt, 1, 2) @ ops[b]
            return ((a, b), False) if (a, b) in self.grams else ((b, a), True)

        # terms of each component: (rows, cols, gram key, transposed)
        self.terms = []
        for r, c in self.COMPONENTS:
            t = []
            for sa, a in strains[r]:
                for sb, b in strains[c]:
                    k, tr = key(a, b)
                    t.append((sa, sb, k, tr))
                    if r != c:
                        t.append((sb, sa, k, not tr))
            self.terms.append(t)
        self.Gw = np.stack([self._gram(*key("wx", "wx")), self._gram(*key("wy", "wy")),
                            self._gram(*key("wx", "wy")) + self._gram(*key("wy", "wx"))], axis=1)

    def subset(self, idx) -> "PanelUnits":
        """The units of the panels `idx` only (the same basis and null space)."""
        sub = object.__new__(PanelUnits)
        sub.__dict__.update(self.__dict__)
        sub.grams = {k: g[idx] for k, g in self.grams.items()}
        sub.Gw = self.Gw[idx]
        sub.npanels = len(idx)
        return sub

    def _gram(self, k, transposed):
        g = self.grams[k]
        return np.swapaxes(g, 1, 2) if transposed else g

    def stiffness(self, coef: np.ndarray) -> np.ndarray:
        """K (np, n, n) = sum_c coef[:, c] K_c."""
        K = np.zeros((self.npanels, self.n, self.n))
        for c, terms in enumerate(self.terms):
            f = coef[:, c, None, None]
            for sa, sb, k, tr in terms:
                K[:, sa, sb] += f * self._gram(k, tr)
        return K

    def geometric(self, N: np.ndarray) -> np.ndarray:
        """The w block (np, nw, nw) of G = sum_c N[:, c] G_c (zero elsewhere)."""
        return np.einsum("pc,pcij->pij", N, self.Gw)

    def stiffness_quadratic(self, psi: np.ndarray) -> np.ndarray:
        """psi^T K_c psi (np, 9) for bending vectors psi (np, n)."""
        out = np.zeros((self.npanels, len(self.terms)))
        for c, terms in enumerate(self.terms):
            for sa, sb, k, tr in terms:
                out[:, c] += np.einsum("pi,pij,pj->p", psi[:, sa], self._gram(k, tr), psi[:, sb])
        return out

    def geometric_quadratic(self, psi: np.ndarray) -> np.ndarray:
        """psi^T G_c psi (np, 3) (only w enters)."""
        pw = psi[:, :self.nw]
        return np.einsum("pi,pcij,pj->pc", pw, self.Gw, pw)

    def unit_matrices(self):
        """The full unit matrices (np, 9, n, n) and (np, 3, n, n) (for checks)."""
        K = np.stack([self.stiffness(np.eye(9)[None, c].repeat(self.npanels, 0)) for c in range(9)], axis=1)
        G = np.zeros((self.npanels, 3, self.n, self.n))
        G[:, :, :self.nw, :self.nw] = self.Gw
        return K, G


_PSET_CACHE: dict = {}


def cached_panel_set(panels: list[PanelGeometry], order: int = 6, bc: str = "SSSS") -> "PanelSet":
    """A PanelSet for this geometry, reused across designs that share it (the unit
    matrices depend only on the panel corners, the order and the edge conditions)."""
    key = (tuple((p.surface, tuple(np.round(p.corners, 9).ravel())) for p in panels), order, bc)
    ps = _PSET_CACHE.get(key)
    if ps is None:
        if len(_PSET_CACHE) > 16:
            _PSET_CACHE.clear()
        ps = _PSET_CACHE[key] = PanelSet(panels, order=order, bc=bc)
    return ps


def panel_geometries(planform, spars, ribs) -> list[PanelGeometry]:
    """Upper and lower skin panels between the front and rear spars."""
    out = []
    for surface in ("upper", "lower"):
        for sp in skin_panels(planform, spars, ribs):
            c = np.asarray(sp.corners, float)
            out.append(PanelGeometry(surface, c, sp.i, sp.j, sp.area, c.mean(axis=0)))
    return out


def skin_layers_at(model, surface: str, x, y) -> list:
    """[(layer, thickness (n,), fibre angle from +x (n,), deg)] of one skin's layers at
    points, in their design order."""
    seg, xi, eta = model.locate(x, y)
    out = []
    for ly in model.layers:
        if ly.surface != surface:
            continue
        t = np.zeros(len(seg))
        for s in np.unique(seg):
            m = seg == s
            t[m] = legendre_field(ly.thickness[s], xi[m], eta[m])
        out.append((ly, t, ly.angle(np.asarray(x, float), np.asarray(y, float))))
    return out


def skin_laminate_at(model, surface: str, x, y):
    """(A, S, h) of one skin's layers at points (wing axes): A (n, 3, 3), S (n, 2, 2), h (n,)."""
    n = len(np.atleast_1d(x))
    A = np.zeros((n, 3, 3))
    S = np.zeros((n, 2, 2))
    h = np.zeros(n)
    for ly, t, th in skin_layers_at(model, surface, x, y):
        A += qbar(ly.material, th) * t[:, None, None]
        S += qbar_shear(ly.material, th) * t[:, None, None]
        h += t
    return A, SHEAR_CORRECTION * S, h


def skin_resultants(model, q: np.ndarray, surface: str, x, y) -> np.ndarray:
    """Membrane resultants (Nx, Ny, Nxy) lbf/in of one skin at points: A_skin (eps0 + z_s kappa)."""
    q2 = q.reshape(q.shape[0], -1)
    xs, ys = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    seg, _, _ = model.locate(xs, ys)
    z = model.surface_at(seg, xs, ys, surface)
    A, _, _ = skin_laminate_at(model, surface, xs, ys)
    out = []
    for c in range(q2.shape[1]):
        eps = model.fields_at(q2[:, c], xs, ys)["strains"]
        e = eps[:, :3] + z[:, None] * eps[:, 3:6]
        out.append(np.einsum("pij,pj->pi", A, e))
    return out[0] if q.ndim == 1 else np.stack(out)


def skin_bending_at(model, surface: str, x, y, stacking: str = "smeared") -> np.ndarray:
    """D (n, 3, 3) of one skin at points: sum_k Qbar_k W_k(t) over its layers in their
    design order, with the bending weights of `stacking` (`engine.structures.stacking`)."""
    layers = skin_layers_at(model, surface, x, y)
    if not layers:
        return np.zeros((len(np.atleast_1d(x)), 3, 3))
    Qs = [qbar(ly.material, th) for ly, _, th in layers]
    ts = [t for _, t, _ in layers]
    W, _ = bending_weights(np.array(ts).T, stacking)                     # (n, nlayer)
    return np.einsum("lnij,nl->nij", np.array(Qs), W)


def panel_states(model, pset: PanelSet, Q: np.ndarray, stacking: str = "smeared"):
    """Per panel: D, S at the centroid, and the average N for each load case (columns of Q).
    D of the skin's layers with the bending weights of `stacking` (smeared: A h^2 / 12).

    Returns D (np, 3, 3), S (np, 2, 2), N (ncase, np, 3), h (np,).
    """
    cx = np.array([p.centroid[0] for p in pset.panels])
    cy = np.array([p.centroid[1] for p in pset.panels])
    D = np.zeros((len(pset), 3, 3))
    S = np.zeros((len(pset), 2, 2))
    h = np.zeros(len(pset))
    for surface in ("upper", "lower"):
        idx = np.array([k for k, p in enumerate(pset.panels) if p.surface == surface], int)
        if not len(idx):
            continue
        _, Sk, hk = skin_laminate_at(model, surface, cx[idx], cy[idx])
        D[idx] = skin_bending_at(model, surface, cx[idx], cy[idx], stacking)
        S[idx] = Sk
        h[idx] = hk
    Q = Q.reshape(Q.shape[0], -1)
    N = np.zeros((Q.shape[1], len(pset), 3))
    for surface in ("upper", "lower"):      # all panels of a skin in one batch
        idx = [k for k, p in enumerate(pset.panels) if p.surface == surface]
        if not idx:
            continue
        x = np.concatenate([pset.avg_xy[k][0] for k in idx])
        y = np.concatenate([pset.avg_xy[k][1] for k in idx])
        R = skin_resultants(model, Q, surface, x, y)                  # (ncase, npts, 3)
        o = 0
        for k in idx:
            n = len(pset.avg_w[k])
            N[:, k] = np.einsum("p,cpi->ci", pset.avg_w[k], R[:, o:o + n])
            o += n
    return D, S, N, h
