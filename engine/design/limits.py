"""Resource limits of a design file, stated and enforced before any work starts.

The readers refuse a design above these with a SpecError naming the field, the value and
the limit; each limit can be raised for a big machine through the environment variable
beside it (read at each check).  The dense Ritz matrices dominate memory: a wing of
5 Np^2 DOF per segment holds K, M and a factor of (DOF)^2 doubles each, so the DOF bound
of 8,000 keeps one design under about 1.5 GB.  The lattice's influence matrix is
(panels)^2 doubles: 4,000 panels are 128 MB.
"""
from __future__ import annotations

import os

from .fields import SpecError

#: name -> (default, environment variable, what it bounds)
LIMITS = {
    "probes": (10_000, "STEERWING_MAX_PROBES", "recovery points"),
    "load_cases": (200, "STEERWING_MAX_LOAD_CASES", "load cases"),
    "segments": (20, "STEERWING_MAX_SEGMENTS", "planform segments"),
    "dof": (8_000, "STEERWING_MAX_DOF", "Ritz degrees of freedom, 5 x order^2 x segments"),
    "panels": (4_000, "STEERWING_MAX_PANELS", "vortex-lattice panels, n_chord x n_span"),
}


def limit(name: str) -> int:
    """The limit in force: the environment's value if it is set, else the default."""
    default, env, _ = LIMITS[name]
    raw = os.environ.get(env, "").strip()
    if not raw:
        return default
    try:
        return max(1, int(raw))
    except ValueError:
        raise SpecError(env, raw, "a whole number (a resource limit)") from None


def check(name: str, value: int, path: str) -> None:
    """SpecError at `path` when `value` exceeds the limit `name`."""
    n = limit(name)
    if value > n:
        _, env, what = LIMITS[name]
        raise SpecError(path, value, f"at most {n} {what} (the limit of this installation; "
                                     f"{env} raises it on a machine with the memory for it)")
