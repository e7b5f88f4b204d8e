"""Skin-panel buckling in the sizing: the panels between the spars and ribs, their
states (D, S, N) from the wing's strains at averaging points, the lowest buckling
factor of every panel for every load case and its exact design derivatives.

Chain rule through the panel state: lambda(D, S, N) with D = sum_l Qbar_l W_l(t) of the
stacking option (`engine.structures.stacking`: smeared A h^2 / 12 or a repeated
symmetric sub-laminate) and S = 5/6 sum Qbar_s t at the centroid and N = sum_p w_p A_p eps_p averaged
over the panel; dA = sum_l (Qbar_l dt_l + dQbar_l/dtheta t_l dtheta_l), deps = E dq,
and d lambda / d(D, S, N) from the buckling mode (`PanelSet.buckling_sensitivity`).
Units: lbf/in, lbf*in, in.
"""
from __future__ import annotations

import numpy as np

from ..geometry.substructure import Ribs, Spars
from ..structures.laminate import SHEAR_CORRECTION
from ..structures.materials import qbar, qbar_shear
from ..structures.panels import cached_panel_set, panel_geometries
from ..structures.ritz.assembly import STRAIN_TERMS
from ..structures.stacking import bending_weights
from . import constraints as CN
from .stiffness import _dqbar, _dqbar_shear

#: panels whose factor at the starting order is at or above this are not solved again at
#: the raised order (issue 12's worst case: order 7 is 53 % unconservative, so such a
#: panel's converged factor stays above 3.5 / 1.53 = 2.3)
PANEL_SCREEN = 3.5


class PanelBuckling:
    """Mixin of `SizingProblem`: panel buckling factors and their derivatives.
    Uses the parametrisation (`SkinVariables`) and ``design``, ``pf``, ``sub``, ``sp``,
    ``cons``, ``opts``."""

    def _panels(self):
        """Skin panels between the spars and ribs: batched buckling data and, per panel,
        the reduced strain operators at its averaging points and the thickness rows."""
        st = self.design.structure
        spars = Spars(st.spars.count, st.spars.positions)
        ribs = Ribs(st.ribs.count, st.ribs.positions) if st.ribs else Ribs(0)
        self.panel_order = self.opts.panel_order
        self.buckling_target = 1.0                 # raised when the order cannot rise further
        self.pset = self.pset_base = cached_panel_set(panel_geometries(self.pf, spars, ribs), order=self.panel_order)
        T = self.cons.T
        ops, rows, ys = [], [], []
        for k, pg in enumerate(self.pset.panels):
            x, y = self.pset.avg_xy[k]
            xs = np.append(x, pg.centroid[0])
            yy = np.append(y, pg.centroid[1])
            _, xi, eta = self.sub.locate(xs, yy)
            qf = self.sp.points(xi, eta)
            E = np.zeros((qf.npts, 8, self.sp.ndof))
            for r, f, d in STRAIN_TERMS:
                E[:, r, f * self.sp.nb:(f + 1) * self.sp.nb] += qf.G[d]
            Er = E @ T
            seg = self.sub.segments[0]
            z = (seg.z_upper if pg.surface == "upper" else seg.z_lower)(qf.x, qf.y)
            ops.append(Er[:, :3] + z[:, None, None] * Er[:, 3:6])          # surface strain (pts, 3, nfree)
            rows.append(CN.gauge_rows(self.opts.nt, xi, eta))               # thickness rows (pts, nc)
            ys.append(qf.y)
        self.p_ops, self.p_rows, self.p_y = ops, rows, ys

    def raise_buckling_target(self, by: float):
        """Demand lambda >= target + by at the current order (the order is at its limit and
        the check order still finds the design short)."""
        self.buckling_target += float(by)
        self._cache_x = self._cache = None

    def set_panel_order(self, order: int):
        """Re-mesh every panel's buckling model at Ritz order `order` (the averaging points,
        and so the strain operators, do not depend on it)."""
        self.panel_order = int(order)
        self.pset = cached_panel_set(self.pset.panels, order=self.panel_order)
        self._cache_x = self._cache = None

    def panel_buckling(self, x, Qr, dQ=None):
        """Lowest buckling factor of every panel for every load case, (ncase, npanels);
        with dQ (nfree, nx, ncase) also its exact derivatives (ncase, npanels, nx).

        Chain rule through the panel state: lambda(D, S, N) with D = sum_l Qbar_l W_l(t)
        (W the stacking's bending weights: A h^2 / 12 smeared) and
        S = 5/6 sum Qbar_s t at the centroid and N = sum_p w_p A_p eps_p averaged over the
        panel; dA = sum_l (Qbar_l dt_l + dQbar_l/dtheta t_l dtheta_l), deps = E dq, and
        d lambda / d(D, S, N) from the buckling mode (`PanelSet.buckling_sensitivity`)."""
        th = self.angles_of(x)
        tc = self.thickness_coeffs(x).reshape(len(self.groups), -1)
        nP, nc_ = len(self.pset), Qr.shape[1]
        grad = dQ is not None
        nx = self.nx
        D = np.zeros((nP, 3, 3))
        S = np.zeros((nP, 2, 2))
        N = np.zeros((nc_, nP, 3))
        if grad:
            dD = np.zeros((nP, 3, 3, nx))
            dS = np.zeros((nP, 2, 2, nx))
            dN = np.zeros((nc_, nP, 3, nx))
        for k, pg in enumerate(self.pset.panels):
            npt = len(self.p_y[k])
            A = np.zeros((npt, 3, 3))
            Sh = np.zeros((npt, 2, 2))
            Qc, dQc, tcen, dtcen = [], [], [], []       # the layers at the centroid, in stacking order
            if grad:
                dA = np.zeros((npt, 3, 3, nx))
                dSh = np.zeros((npt, 2, 2, nx))
                dang = self._angle_sensitivity(pg.surface, self.p_y[k])      # per angle variable
            for il, (surf, phi) in enumerate(self.layers):
                if surf != pg.surface or not np.any(self.mix[il]):
                    continue
                t = self.p_rows[k] @ (self.mix[il] @ tc)
                ang = self.layer_angle(surf, phi, th, self.p_y[k])
                Qb, Qs = qbar(self.mat, ang), qbar_shear(self.mat, ang)
                A += Qb * t[:, None, None]
                Sh += Qs * t[:, None, None]
                Qc.append(Qb[-1])
                tcen.append(t[-1])
                if grad:
                    dt = np.zeros((npt, nx))
                    for g in np.flatnonzero(self.mix[il]):
                        dt[:, g * self.nc:(g + 1) * self.nc] = self.mix[il, g] * self.p_rows[k]
                    dA += Qb[..., None] * dt[:, None, None, :]
                    dSh += Qs[..., None] * dt[:, None, None, :]
                    dtcen.append(dt[-1])
                    dq = np.zeros((3, 3, nx))              # dQbar/dx at the centroid (angles only)
                    if self.n_ang:
                        dQu = _dqbar(self.mat, ang)
                        dQb = dQu * t[:, None, None]
                        dQs = _dqbar_shear(self.mat, ang) * t[:, None, None]
                        for a, da in enumerate(dang):
                            dA[..., self.n_t + a] += dQb * da[:, None, None]
                            dSh[..., self.n_t + a] += dQs * da[:, None, None]
                            dq[..., self.n_t + a] = dQu[-1] * da[-1]
                    dQc.append(dq)
            eps = np.einsum("pij,jc->pci", self.p_ops[k], Qr)                # (pts, ncase, 3)
            w = self.pset.avg_w[k]
            N[:, k] = np.einsum("p,pij,pcj->ci", w, A[:-1], eps[:-1])
            # bending stiffness at the centroid: D = sum_l Qbar_l W_l(t) (`engine.structures.stacking`)
            Wl, dWl = bending_weights(np.array(tcen), self.opts.stacking)
            Qc = np.array(Qc)
            D[k] = np.einsum("lij,l->ij", Qc, Wl)
            S[k] = SHEAR_CORRECTION * Sh[-1]
            if grad:
                deps = np.einsum("pij,jxc->pcix", self.p_ops[k][:-1], dQ)     # (pts, ncase, 3, nx)
                dN[:, k] = (np.einsum("p,pijx,pcj->cix", w, dA[:-1], eps[:-1])
                            + np.einsum("p,pij,pcjx->cix", w, A[:-1], deps))
                dW = np.einsum("lm,mx->lx", dWl, np.array(dtcen))             # dW_l/dx
                dD[k] = np.einsum("lij,lx->ijx", Qc, dW) + np.einsum("lijx,l->ijx", np.array(dQc), Wl)
                dS[k] = SHEAR_CORRECTION * dSh[-1]
        if not grad:
            return np.array([self._screened(D, S, N[c], False) for c in range(nc_)])
        comp = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]
        dcoef = np.stack([dD[:, i, j] for i, j in comp] + [dS[:, i, j] for i, j in ((0, 0), (0, 1), (1, 1))],
                         axis=1)                                             # (np, 9, nx)
        lams, dlams = [], []
        for c in range(nc_):
            lam, dk, dn = self._screened(D, S, N[c], True)
            lams.append(lam)
            dlams.append(np.einsum("pk,pkx->px", dk, dcoef) + np.einsum("pk,pkx->px", dn, dN[c]))
        return np.array(lams), np.array(dlams)

    def _screened(self, D, S, N, grad: bool):
        """The lowest factor of every panel (and with `grad` its derivatives with respect
        to the nine stiffness components and the three resultants) at the current panel
        order.  Above the starting order, only the panels whose starting-order factor is
        below `PANEL_SCREEN` are solved again: Ritz factors fall as the order rises (nested
        bases) by at most about a third here, so a panel above the screen stays far from
        critical; the others keep their starting-order values."""
        base = self.pset_base
        if self.pset is base:
            return base.buckling_sensitivity(D, S, N) if grad else base.buckling(D, S, N)[:, 0]
        if grad:
            lam, dk, dn = base.buckling_sensitivity(D, S, N)
        else:
            lam = base.buckling(D, S, N)[:, 0]
        act = np.flatnonzero(lam < PANEL_SCREEN)
        if len(act):
            sub = self.pset.subset(act)
            if grad:
                lam[act], dk[act], dn[act] = sub.buckling_sensitivity(D[act], S[act], N[act])
            else:
                lam[act] = sub.buckling(D[act], S[act], N[act])[:, 0]
        return (lam, dk, dn) if grad else lam
