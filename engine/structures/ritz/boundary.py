"""Boundary conditions by the null-space method (Appendix B, eqs. 39-45).

Constraints are linear rows A q = 0 on groups of fields: the in-plane pair (u, v)
and each of w, phi_x, phi_y on its own.  Edge conditions sample a field along an
edge (w for S; w, phi_x, phi_y for C; u, v for an in-plane fixed edge) at 2 Np
Chebyshev-Lobatto points, more than the Np + 1 needed to pin a polynomial of degree
Np - 1.  The transformation q = T qbar is block diagonal by group; each block is
the null space of its rows (scipy.linalg.null_space, SVD with relative tolerance).

In-plane rigid-body motion of a panel with no in-plane fixed edge is removed by the
three integral conditions  int u dA = int v dA = int (x - xc) v - (y - yc) u dA = 0.
Under self-equilibrated edge tractions they give the same strains as any statically
determinate set of point supports, and, unlike point supports (whose compliance is
singular in 2D elasticity and grows with the polynomial order), they add no
spurious low-frequency in-plane mode to the vibration spectrum.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import null_space

from .assembly import FIELDS, PX, PY, RitzSpace, U, V, W
from .basis import tensor_basis

EDGE_FIELDS = {"S": (W,), "C": (W, PX, PY), "F": ()}
INPLANE_FIELDS = {"T": (), "X": (U, V)}
GROUPS = ((U, V), (W,), (PX,), (PY,))


def _group_of(field: int) -> int:
    return next(i for i, g in enumerate(GROUPS) if field in g)


class Constraints:
    """Null-space transformation T (ndof x nfree), block diagonal by groups of DOF.

    groups: index arrays into the full coefficient vector; rows[g]: constraint rows
    (m, len(groups[g])) acting on group g's DOF.  DOF outside every group do not exist.
    """

    def __init__(self, ndof: int, groups, rows: dict[int, list[np.ndarray]], rcond: float = 1e-10):
        self.ndof = int(ndof)
        self.groups = [np.asarray(g, int) for g in groups]
        self.blocks: list[np.ndarray] = []
        for gi, g in enumerate(self.groups):
            if rows.get(gi):
                A = np.vstack(rows[gi])
                A = A / np.abs(A).max(axis=1, keepdims=True)
                self.blocks.append(null_space(A, rcond=rcond))
            else:
                self.blocks.append(np.eye(len(g)))
        sizes = [b.shape[1] for b in self.blocks]
        self.free_offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.nfree = int(self.free_offsets[-1])
        self._contiguous = [bool(len(g)) and np.all(np.diff(g) == 1) for g in self.groups]

    def _dof(self, gi):
        g = self.groups[gi]
        return slice(int(g[0]), int(g[-1]) + 1) if self._contiguous[gi] else g

    def free_slice_group(self, gi: int) -> slice:
        return slice(int(self.free_offsets[gi]), int(self.free_offsets[gi + 1]))

    def free_slice(self, field: int) -> slice:
        """Reduced DOF of a single-field group of a plate (w, phi_x, phi_y)."""
        gi = _group_of(field)
        if len(GROUPS[gi]) != 1:
            raise ValueError(f"field {FIELDS[field]} shares its reduced DOF with others")
        return self.free_slice_group(gi)

    @property
    def T(self) -> np.ndarray:
        T = np.zeros((self.ndof, self.nfree))
        for gi, b in enumerate(self.blocks):
            T[self.groups[gi][:, None], np.arange(self.free_offsets[gi], self.free_offsets[gi + 1])] = b
        return T

    def reduce(self, K: np.ndarray) -> np.ndarray:
        """T^T K T, block by block."""
        Kr = np.empty((self.nfree, self.nfree))
        for gi, bi in enumerate(self.blocks):
            left = bi.T @ K[self._dof(gi), :]
            for gj, bj in enumerate(self.blocks):
                Kr[self.free_slice_group(gi), self.free_slice_group(gj)] = left[:, self._dof(gj)] @ bj
        return Kr

    def reduce_vector(self, F: np.ndarray) -> np.ndarray:
        return np.concatenate([b.T @ F[self._dof(gi)] for gi, b in enumerate(self.blocks)], axis=0)

    def expand(self, qr: np.ndarray) -> np.ndarray:
        """Full coefficient vector(s) from reduced ones: q = T qr (qr (nfree,) or (nfree, k))."""
        q = np.zeros((self.ndof,) + qr.shape[1:])
        for gi, b in enumerate(self.blocks):
            q[self._dof(gi)] = b @ qr[self.free_slice_group(gi)]
        return q


class RowBuilder:
    """Collects constraint rows per field group."""

    def __init__(self, space: RitzSpace):
        self.space = space
        self.rows: dict[int, list[np.ndarray]] = {}

    def add(self, field: int, B: np.ndarray):
        """Rows B (m, nb) acting on one field."""
        gi = _group_of(field)
        g = GROUPS[gi]
        R = np.zeros((B.shape[0], len(g) * self.space.nb))
        k = g.index(field)
        R[:, k * self.space.nb:(k + 1) * self.space.nb] = B
        self.rows.setdefault(gi, []).append(R)

    def add_inplane(self, Bu: np.ndarray, Bv: np.ndarray):
        """Rows acting on u and v jointly: Bu q_u + Bv q_v = 0."""
        self.rows.setdefault(_group_of(U), []).append(np.hstack([Bu, Bv]))

    def build(self) -> "Constraints":
        nb = self.space.nb
        groups = [np.arange(g[0] * nb, (g[-1] + 1) * nb) for g in GROUPS]
        return Constraints(self.space.ndof, groups, self.rows)


def edge_rows(space: RitzSpace, edge: int, n_samples: int | None = None) -> np.ndarray:
    """Basis values (m, nb) at Chebyshev-Lobatto points along an edge (0-based)."""
    m = n_samples or 2 * space.order
    s = -np.cos(np.pi * np.arange(m) / (m - 1))
    xi, eta = space.map.edge_points(edge, s)
    return tensor_basis(space.order, xi, eta)[0]


def rigid_inplane_rows(space: RitzSpace):
    """(Bu, Bv) rows of the three integral conditions removing in-plane rigid motion."""
    qf = space.quad
    B = qf.G[0] * qf.weight[:, None]
    xc, yc = space.map.centroid()
    Bu = np.vstack([B.sum(0), np.zeros(space.nb), -((qf.y - yc)[:, None] * B).sum(0)])
    Bv = np.vstack([np.zeros(space.nb), B.sum(0), ((qf.x - xc)[:, None] * B).sum(0)])
    return Bu, Bv


def inplane_letters(bc: str, inplane: str | None) -> str:
    """The in-plane condition of each edge: T (traction) or X (u = v = 0).

    Default: every edge carries traction, except that a panel with both a free and a
    clamped edge (a cantilever) has its clamped edges fixed in-plane.
    """
    if inplane:
        return inplane.upper()
    bc = bc.upper()
    if "F" in bc and "C" in bc:
        return "".join("X" if b == "C" else "T" for b in bc)
    return "TTTT"


def plate_constraints(space: RitzSpace, bc: str, inplane: str | None = None) -> tuple[Constraints, str]:
    """Constraints of a panel with edge letters `bc` (S/C/F) and in-plane letters
    (see inplane_letters).  Returns the constraints and the in-plane letters used."""
    bc = bc.upper()
    ip = inplane_letters(bc, inplane)
    rb = RowBuilder(space)
    for k, (b, i) in enumerate(zip(bc, ip)):
        for f in EDGE_FIELDS[b] + INPLANE_FIELDS[i]:
            rb.add(f, edge_rows(space, k))
    if "X" not in ip:
        rb.add_inplane(*rigid_inplane_rows(space))
    return rb.build(), ip


__all__ = ["Constraints", "RowBuilder", "plate_constraints", "edge_rows", "inplane_letters",
           "rigid_inplane_rows"]
