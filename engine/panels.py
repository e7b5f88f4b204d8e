"""Skin panels of the wing: geometry, laminate and loads from the wing solution, and
their Ritz buckling, all panels batched.

Each skin (upper, lower) is cut into quadrilaterals by the spar and rib lines
(`engine.geometry.substructure.skin_panels`).  For every panel:

* laminate: the skin's layers at the panel centroid (thickness t_k and fibre angle of
  each layer), A = sum Qbar_k t_k, transverse shear S = 5/6 sum Qbar_s,k t_k and a
  *smeared* stacking, D = A h^2 / 12 with h = sum t_k (the layers' material spread
  through the thickness; the equivalent plate does not know a stacking sequence),
  B = 0;
* load: the skin's membrane resultants N = sum_k Qbar_k t_k (eps0 + z_s kappa) of the
  wing solution, averaged over the panel (area-weighted Gauss points), in wing axes
  (x aft, y outboard) — the panel is analysed in the same axes;
* buckling: (K + lambda G(N)) phi = 0 of the flat panel with the Ritz plate basis, edges
  simply supported (w = 0) by default or clamped, under the uniform N (a homogeneous
  panel under uniform edge load has a uniform pre-buckling field: no in-plane solve).

Batching: a panel's bending stiffness is linear in its six D_ij and three S_ij, so each
panel's unit matrices (one per stiffness component, and one per N component for G)
are assembled once per geometry; a design change only recombines them.  The
condensation onto w and the generalised eigenproblems of all panels run as stacked
numpy LAPACK calls.  The buckling margin is lambda - 1 (g = 1 - lambda <= 0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .laminate import SHEAR_CORRECTION
from .materials import qbar, qbar_shear
from .ritz.assembly import DX, DY, PX, PY, VAL, W, RitzSpace
from .ritz.boundary import EDGE_FIELDS, RowBuilder, edge_rows
from .ritz.quadrature import gauss_2d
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
        self._units = []
        for p in panels:
            sp = RitzSpace(p.corners, order, quad_order=order + 4)
            rb = RowBuilder(sp)
            for k, b in enumerate(self.bc):
                for f in EDGE_FIELDS[b]:
                    rb.add(f, edge_rows(sp, k))
            cons = rb.build()
            # bending DOF only: the groups of w, phi_x, phi_y (u, v do not enter)
            keep = np.concatenate([np.arange(cons.free_offsets[g], cons.free_offsets[g + 1]) for g in (1, 2, 3)])
            nw = cons.free_offsets[2] - cons.free_offsets[1]
            qf = sp.quad
            Ks = []
            for (r, c) in _D_COMPONENTS + _S_COMPONENTS:
                C = np.zeros((qf.npts, 8, 8))
                C[:, r, c] = C[:, c, r] = 1.0
                Ks.append(cons.reduce(sp.stiffness(C))[np.ix_(keep, keep)])
            Gs = []
            for comp in range(3):
                N = np.zeros((qf.npts, 3))
                N[:, comp] = 1.0
                Gs.append(cons.reduce(sp.geometric(N))[np.ix_(keep, keep)])
            self._units.append((np.array(Ks), np.array(Gs)))
            self.nw = nw
            self.nkeep = len(keep)
        self.K_units = np.array([u[0] for u in self._units])  # (np, 9, n, n)
        self.G_units = np.array([u[1] for u in self._units])  # (np, 3, n, n)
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

    def buckling(self, D: np.ndarray, S: np.ndarray, N: np.ndarray, n: int = 1) -> np.ndarray:
        """Lowest positive buckling factors (npanels, n); inf where the panel cannot buckle.

        D (np, 3, 3), S (np, 2, 2) panel stiffness; N (np, 3) = (Nx, Ny, Nxy) lbf/in.
        """
        # each unit matrix has C[r, c] = C[c, r] = 1: K = sum of component * unit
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
        gc = np.einsum("pi,pcij,pj->pc", psi, self.G_units, psi)              # psi^T G_c psi
        den = np.einsum("pc,pc->p", N, gc)                                    # psi^T G psi (< 0)
        kc = np.einsum("pi,pcij,pj->pc", psi, self.K_units, psi)              # psi^T K_c psi
        ok = np.isfinite(lam) & (den < 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            dk = np.where(ok[:, None], -kc / den[:, None], 0.0)
            dn = np.where(ok[:, None], -lam[:, None] * gc / den[:, None], 0.0)
        return lam, dk, dn

    def _solve(self, D, S, N, n, vectors):
        coef = np.stack([D[:, 0, 0], D[:, 0, 1], D[:, 1, 1], D[:, 0, 2], D[:, 1, 2], D[:, 2, 2],
                         S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]], axis=1)
        K = np.einsum("pc,pcij->pij", coef, self.K_units)
        G = np.einsum("pc,pcij->pij", N, self.G_units)
        nw = self.nw
        Kaa, Kao, Koo = K[:, :nw, :nw], K[:, :nw, nw:], K[:, nw:, nw:]
        X = np.linalg.solve(Koo, np.swapaxes(Kao, 1, 2))             # Koo^-1 Koa
        Sw = Kaa - Kao @ X
        Sw = 0.5 * (Sw + np.swapaxes(Sw, 1, 2))
        L = np.linalg.cholesky(Sw)
        Gm = -G[:, :nw, :nw]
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
    from .geometry.substructure import skin_panels
    out = []
    for surface in ("upper", "lower"):
        for sp in skin_panels(planform, spars, ribs):
            c = np.asarray(sp.corners, float)
            out.append(PanelGeometry(surface, c, sp.i, sp.j, sp.area, c.mean(axis=0)))
    return out


def skin_laminate_at(model, surface: str, x, y):
    """(A, S, h) of one skin's layers at points (wing axes): A (n, 3, 3), S (n, 2, 2), h (n,)."""
    seg, xi, eta = model.locate(x, y)
    n = len(seg)
    A = np.zeros((n, 3, 3))
    S = np.zeros((n, 2, 2))
    h = np.zeros(n)
    for ly in model.layers:
        if ly.surface != surface:
            continue
        t = np.zeros(n)
        for s in np.unique(seg):
            m = seg == s
            t[m] = legendre_field(ly.thickness[s], xi[m], eta[m])
        th = ly.angle(np.asarray(x, float), np.asarray(y, float))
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


def panel_states(model, pset: PanelSet, Q: np.ndarray):
    """Per panel: D, S at the centroid, and the average N for each load case (columns of Q).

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
        A, Sk, hk = skin_laminate_at(model, surface, cx[idx], cy[idx])
        D[idx] = A * (hk ** 2 / 12)[:, None, None]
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
