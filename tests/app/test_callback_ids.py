"""No two callbacks share an id.  Dash names a callback by its outputs, and a duplicate output
(``allow_duplicate``) by its outputs plus a hash of its inputs and states: two callbacks with
the same output, inputs and states get one id, the later one replaces the earlier in the
callback map, and every request of the earlier is then refused (found: the job re-attach's
Cancel and the Verify page's own Cancel)."""
from __future__ import annotations

import collections


def test_every_callback_has_an_id_of_its_own(dash_app):
    from dash import _callback

    # before the first request the page callbacks sit in Dash's global list
    ids = [c["output"] for c in list(dash_app._callback_list) + list(_callback.GLOBAL_CALLBACK_LIST)]
    assert ids, "no callbacks registered"
    dup = [k for k, n in collections.Counter(ids).items() if n > 1]
    assert not dup, dup
