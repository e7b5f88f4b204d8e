"""Several starts of the angle variables: the sized weight must not depend on where one
starts.  Reference (issue 12, item 5): case 2b of Table 6-3 started from theta = +30 deg
alone "converges" to a local optimum far heavier than from the default start; with the
starts {-45, -20, 0, +20} deg the lightest feasible start goes on, so the result is no
heavier than any single start's, and every start is reported.  The starts are compared
by the weight of their short-stage designs thickened to feasibility (a short run may end a
little infeasible)."""
from dataclasses import replace

import pytest

from engine.design.matrix import load_matrix
from engine.sizing import SizingOptions, optimize
from engine.sizing.trade import _design, _options, _starts_text

pytestmark = pytest.mark.slow


def test_best_of_several_starts_is_kept_and_every_start_reported():
    m = load_matrix("henson-table-6-3")
    case = next(c for c in m["cases"] if c["case"] == "2b")
    opts = _options(m, case)
    assert opts.starts == SizingOptions().starts == (-45.0, -20.0, 0.0, 20.0)
    multi = optimize(_design(m), opts)
    assert multi.feasible and len(multi.starts) == 4
    assert [s["theta0"] for s in multi.starts] == [-45.0, -20.0, 0.0, 20.0]
    assert sum(s["chosen"] for s in multi.starts) == 1
    chosen = next(s for s in multi.starts if s["chosen"])
    # compared by the weight of each start's design thickened until every constraint holds
    assert chosen["weight_feasible"] == min(s["weight_feasible"] for s in multi.starts)
    assert all(s["weight_feasible"] >= s["weight"] * (1 - 1e-9) for s in multi.starts)
    single = optimize(_design(m), replace(opts, starts=(30.0,)))
    assert single.feasible
    assert multi.weight <= single.weight * (1 + 1e-3)
    text = _starts_text(multi.starts)
    assert text.count(" lb (") == 4 and "*" in text
    assert optimize(_design(m), replace(opts, starts=None, maxiter=3)).starts == []
    with pytest.raises(ValueError, match="starts"):
        SizingOptions(starts=())
