"""The panel Ritz model against converged CalculiX S8R solutions of the same panels.

Reference: tests/data/plate_fe_reference.json, written by `python -m engine.fem.plate_reference`
(two meshes per case, 24x24 and 48x48 S8R, the finer kept, every value converged to
< 0.6 % between meshes; the file records the meshes, changes and the full design of
each case).  Targets (issue #2): the first ten frequencies within 2 % and buckling
factors within 3 %, straight and steered laminates, SSSS / CCCC / CFFF, square and
general quadrilateral.  The Ritz side runs at order 14 (980 DOF).
"""
import json
from pathlib import Path

import numpy as np
import pytest

from engine import design as spec
from engine.structures.plate import Plate
from engine.structures.ritz.assembly import W

REF = json.loads((Path(__file__).resolve().parents[1] / "data" / "plate_fe_reference.json").read_text())
CASES = {c["id"]: c for c in REF["cases"]}
FREQ = [k for k, c in CASES.items() if c["analysis"] == "modes"]
BUCK = [k for k, c in CASES.items() if c["analysis"] == "buckling" and c.get("buckling_verified")]
ORDER = 14


def bending_frequencies(p: Plate, n: int) -> np.ndarray:
    """The first n modes whose kinetic energy is mostly transverse (the reference lists
    bending modes; in-plane membrane modes of a free-edged panel are excluded)."""
    m = p.modes(n + 6)
    M = p.space.mass(p.laminate.inertia())
    nb = p.space.nb
    keep = []
    for j in range(m.q.shape[1]):
        q = m.q[:, j]
        tot = q @ M @ q
        w = q[W * nb:(W + 1) * nb] @ M[W * nb:(W + 1) * nb, W * nb:(W + 1) * nb] @ q[W * nb:(W + 1) * nb]
        if w > 0.5 * tot:
            keep.append(m.frequencies_hz[j])
    return np.array(keep[:n])


@pytest.mark.parametrize("case_id", FREQ)
def test_first_ten_frequencies_within_2_percent(case_id):
    c = CASES[case_id]
    d = dict(c["design"], order=ORDER, analyses=["modes"])
    ref = np.array(c["reference"], float)
    f = bending_frequencies(Plate(spec.from_dict(d)), len(ref))
    np.testing.assert_allclose(f, ref, rtol=0.02)


@pytest.mark.parametrize("case_id", BUCK)
def test_buckling_factors_within_3_percent(case_id):
    c = CASES[case_id]
    d = dict(c["design"], order=ORDER, analyses=["buckling"])
    ref = np.array(c["reference"], float)[:3]
    lam = Plate(spec.from_dict(d)).buckling(n=3).factors
    np.testing.assert_allclose(lam, ref, rtol=0.03)
