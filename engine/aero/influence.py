"""Horseshoe-vortex induced velocities (Biot-Savart) and the vortex lattice's influence
matrix (AIC).  Lengths in inches; velocities per unit circulation (1/in).

* **Horseshoe** j: a bound segment A_j -> B_j (the panel's quarter-chord line, inboard to
  outboard edge) and two *semi-infinite straight trailing legs along +x* (the body x
  axis, i.e. the freestream at alpha = 0: the classical linear wake; following the
  freestream at angle alpha would change results by O(alpha^2)), out of B_j and, coming
  from +x infinity, into A_j.  Positive circulation with A -> B along +y gives lift up
  for a freestream along +x.
* **Finite segment** a -> b at point p, with r0 = b - a, r1 = p - a, r2 = p - b:

      v = Gamma / (4 pi) * (r1 x r2) [r0 . (r1/|r1| - r2/|r2|)] / (|r1 x r2|^2 + |r0|^2 delta^2)

* **Semi-infinite leg** from q along +x, r = p - q (sign + for the leg leaving B, - for
  the one entering A):

      v = +- Gamma / (4 pi) * (x^ x r) (1 + x^ . r / |r|) / (|x^ x r|^2 + delta^2)

  ``delta`` (``core``, in) is added in quadrature to the distance from each vortex line:
  numerical safety for points on or near a line (the velocity on a line's extension is
  zero).
* **Symmetry.**  The image of every horseshoe in the plane y = 0 (the other half wing,
  same circulation: bound segment B' -> A' with y negated) is included.
* **Influence matrix** A_ij = (v_j + v_j')(P_i) . n_i per unit Gamma: the normalwash at
  collocation point P_i (unit normal n_i) of horseshoe j and its image; the lattice
  solves sum_j A_ij Gamma_j / V = rhs_i.  For compressibility (Prandtl-Glauert /
  Goethert) it is evaluated on the geometry stretched in x by 1/beta, and the x
  velocity of the stretched problem is mapped back by u = u'/beta
  (phi(x, y, z) = phi'(x/beta, y, z)).  For the planar lattice (everything in z = 0)
  only the z velocity is needed and a faster kernel shares the trailing legs of
  neighbouring strips.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["horseshoe_velocity", "influence_matrix"]

FOUR_PI = 4.0 * math.pi


# -- Biot-Savart -----------------------------------------------------------------------

def _bound_planar(px, py, ax, ay, bx, by, c2):
    """z velocity x 4 pi of unit finite segments (a -> b) at points p, all in z = 0."""
    r1x, r1y = px - ax, py - ay
    r2x, r2y = px - bx, py - by
    r1 = np.sqrt(r1x * r1x + r1y * r1y)
    r1 += 1e-300
    r2 = np.sqrt(r2x * r2x + r2y * r2y)
    r2 += 1e-300
    r0x, r0y = bx - ax, by - ay
    cz = r1x * r2y
    cz -= r1y * r2x
    dot = (r1x / r1 - r2x / r2) * r0x
    dot += (r1y / r1 - r2y / r2) * r0y
    den = cz * cz
    den += (r0x * r0x + r0y * r0y) * c2
    return cz * dot / den


def _leg_planar(px, py, qx, qy, c2):
    """z velocity x 4 pi of unit semi-infinite lines from q along +x, all in z = 0:
    (x^ x r)_z (1 + x^.r/|r|) / |x^ x r|^2 with r = p - q."""
    rx, ry = px - qx, py - qy
    r = np.sqrt(rx * rx + ry * ry)
    r += 1e-300
    return ry * (1.0 + rx / r) / (ry * ry + c2)


def _segments_3d(P, S, E, c2):
    """Velocity x 4 pi at P (n, 3) of horseshoes S[j] -> E[j] (m, 3) with legs along +x:
    the three components (n, m) each."""
    px, py, pz = P[:, 0:1], P[:, 1:2], P[:, 2:3]
    r1x, r1y, r1z = px - S[None, :, 0], py - S[None, :, 1], pz - S[None, :, 2]
    r2x, r2y, r2z = px - E[None, :, 0], py - E[None, :, 1], pz - E[None, :, 2]
    r1 = np.sqrt(r1x * r1x + r1y * r1y + r1z * r1z) + 1e-300
    r2 = np.sqrt(r2x * r2x + r2y * r2y + r2z * r2z) + 1e-300
    r0x, r0y, r0z = (E - S)[None, :, 0], (E - S)[None, :, 1], (E - S)[None, :, 2]
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    dot = r0x * (r1x / r1 - r2x / r2) + r0y * (r1y / r1 - r2y / r2) + r0z * (r1z / r1 - r2z / r2)
    f = dot / (cx * cx + cy * cy + cz * cz + (r0x * r0x + r0y * r0y + r0z * r0z) * c2)
    vx, vy, vz = cx * f, cy * f, cz * f
    # semi-infinite leg from Q along +x at r = P - Q: (x^ x r) = (0, -rz, ry)
    for rx, ry, rz, rr, sgn in ((r2x, r2y, r2z, r2, 1.0), (r1x, r1y, r1z, r1, -1.0)):
        g = sgn * (1.0 + rx / rr) / (ry * ry + rz * rz + c2)
        vy -= rz * g
        vz += ry * g
    return vx, vy, vz


def horseshoe_velocity(P, A, B, core: float = 1e-9, chunk: int = 64) -> np.ndarray:
    """Velocity per unit circulation at points ``P`` (n, 3) induced by the horseshoe
    vortices with bound segments ``A[j] -> B[j]`` (m, 3) and semi-infinite trailing legs
    along +x out of B[j] and (coming from +x infinity) into A[j].

    Positive circulation with A -> B along +y gives lift up for a freestream along +x
    (and downwash behind the bound segment).  Returns (n, m, 3).  ``core`` (length) is
    added in quadrature to the distance from each vortex line (numerical safety for
    points on or near a line; the velocity on a line's extension is zero).  Evaluated in
    blocks of ``chunk`` points to stay in cache.
    """
    P, A, B = (np.asarray(a, float) for a in (P, A, B))
    c2 = float(core) ** 2
    out = np.empty((len(P), len(A), 3))
    for i0 in range(0, len(P), chunk):
        vx, vy, vz = _segments_3d(P[i0:i0 + chunk], A, B, c2)
        out[i0:i0 + chunk, :, 0], out[i0:i0 + chunk, :, 1], out[i0:i0 + chunk, :, 2] = vx, vy, vz
    return out / FOUR_PI


def _planar_lattice_w(P, A, B, ns, nc, c2, chunk=64):
    """Normal (z) velocity per unit circulation at the planar collocation points P of the
    planar lattice's horseshoes (strip-major A, B) plus their mirror images in y = 0.

    Neighbouring strips share their trailing-leg lines (B of strip j = A of strip j+1),
    so the legs are evaluated once per strip-edge point: horseshoe (j, k) =
    bound + leg(edge j+1) - leg(edge j); its image = image bound + leg'(edge j) -
    leg'(edge j+1) with leg' from the mirrored edge points."""
    m = ns * nc
    Ar, Br = A.reshape(ns, nc, 3), B.reshape(ns, nc, 3)
    E = np.concatenate([Ar[:, :, :2], Br[-1:, :, :2]], axis=0).reshape(-1, 2)   # ((ns+1) nc, 2)
    ne = len(E)
    # bound segments: real A -> B, image B' -> A' (y negated)
    Sx = np.concatenate([A[:, 0], B[:, 0]])[None, :]
    Sy = np.concatenate([A[:, 1], -B[:, 1]])[None, :]
    Ex = np.concatenate([B[:, 0], A[:, 0]])[None, :]
    Ey = np.concatenate([B[:, 1], -A[:, 1]])[None, :]
    Lx = np.concatenate([E[:, 0], E[:, 0]])[None, :]
    Ly = np.concatenate([E[:, 1], -E[:, 1]])[None, :]
    out = np.empty((len(P), m))
    for i0 in range(0, len(P), chunk):
        px, py = P[i0:i0 + chunk, 0:1], P[i0:i0 + chunk, 1:2]
        wb = _bound_planar(px, py, Sx, Sy, Ex, Ey, c2)
        wl = _leg_planar(px, py, Lx, Ly, c2)
        D = (wl[:, :ne] - wl[:, ne:]).reshape(-1, ns + 1, nc)
        out[i0:i0 + chunk] = wb[:, :m] + wb[:, m:] + (D[:, 1:] - D[:, :-1]).reshape(-1, m)
    out /= FOUR_PI
    return out


def _mirror(p):
    q = np.array(p, float, copy=True)
    q[:, 1] *= -1.0
    return q


def influence_matrix(C, A, B, normal, beta: float, core: float, surface: str,
                     ns: int, nc: int) -> np.ndarray:
    """AIC (n_panels, n_panels), 1/in: normalwash at the collocation points ``C`` (normals
    ``normal``) per unit circulation of the horseshoes ``A[j] -> B[j]`` plus their mirror
    images, on the geometry stretched in x by 1/``beta`` (module docstring).  ``ns`` x
    ``nc`` strip-major panels; ``surface`` "planar" (all points in z = 0: the shared-leg
    z kernel) or "camber" (the general 3-D kernel); ``core`` in."""
    # influence matrix (stretched x for compressibility), real + mirror horseshoes
    st = np.array([1.0 / beta, 1.0, 1.0])
    Ps, As, Bs = C * st, A * st, B * st
    n = normal
    if surface == "planar":
        aic = _planar_lattice_w(Ps, As, Bs, ns, nc, core ** 2) * n[:, 2:3]
    else:
        m = ns * nc
        V = horseshoe_velocity(Ps, np.vstack([As, _mirror(Bs)]), np.vstack([Bs, _mirror(As)]), core)
        V = V[:, :m] + V[:, m:]
        # physical velocity from the stretched problem: u = u'/beta (phi = phi'(x/beta, y, z))
        aic = (V[..., 0] / beta) * n[:, 0:1] + V[..., 1] * n[:, 1:2] + V[..., 2] * n[:, 2:3]
    return aic
