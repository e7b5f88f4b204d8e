"""Hostile requests (issue 13, the app findings fixed so far): a preset that is not one
the page offered never reaches the file system, and an oversized request is refused
before it is read.  Each test failed before its fix."""
from contextvars import copy_context

import pytest
from dash import no_update
from dash._callback_context import context_value
from dash._utils import AttributeDict

from engine.design.presets import design_names, load_design


def _as_preset_trigger(fn, *args):
    def run():
        context_value.set(AttributeDict(triggered_inputs=[{"prop_id": "design-preset.value"}]))
        return fn(*args)
    return copy_context().run(run)


@pytest.mark.parametrize("name", ["../../../../etc/passwd", "/etc/passwd", "../presets/business-jet",
                                  "..\\\\presets\\\\business-jet", "trades/henson-table-6-3", 7, ["business-jet"]])
def test_a_preset_is_a_name_from_the_list_never_a_path(name):
    with pytest.raises(KeyError) as e:
        load_design(name)
    assert "known: " + ", ".join(design_names()) in str(e.value)
    assert "passwd" not in str(e.value) and "/" not in str(e.value).split("known:")[0]


@pytest.mark.parametrize("name", ["../../../../etc/passwd", "/work/main/engine/design/presets/business-jet",
                                  "henson-trapezoidal-plate.json", 3.5])
def test_design_page_refuses_presets_it_did_not_offer(dash_app, name):
    import app.pages.design as page
    out = _as_preset_trigger(page.load_design, name, None, None)
    assert out["message_hidden"] is False and "alert" in out["message_class"]
    text = " ".join(str(getattr(c, "children", c)) for c in out["message"])
    assert text.startswith("No such wing preset.") and "passwd" not in text and "kind" not in text
    assert all(v is no_update for v in out["values"].values())      # the current design is kept
    assert out["template"] is no_update and out["preset"] is no_update


def test_oversized_request_is_refused_before_it_is_read(dash_app):
    limit = dash_app.server.config["MAX_CONTENT_LENGTH"]
    assert limit == 4 * 2**20
    client = dash_app.server.test_client()
    r = client.post("/_dash-update-component", data=b"x" * (limit + 1),
                    headers={"Content-Type": "application/json"})
    assert r.status_code == 413
    ok = client.post("/_dash-update-component", data=b"{}", headers={"Content-Type": "application/json"})
    assert ok.status_code != 413


def test_uploads_and_links_with_deep_nesting_or_nan_are_clear_errors():
    import base64
    import zlib

    from app.designs.fields import DesignFileError
    from app.designs.files import decode_design, read_design_file
    deep = '{"kind": "wing", "x": ' + "[" * 20_000 + "]" * 20_000 + "}"
    with pytest.raises(DesignFileError, match="nested at most"):
        read_design_file(deep, "deep.json")
    with pytest.raises(DesignFileError, match="finite number"):
        read_design_file('{"name": "x", "order": NaN}', "nan.json")
    token = base64.urlsafe_b64encode(zlib.compress(deep.encode())).decode().rstrip("=")
    with pytest.raises(DesignFileError, match="nested at most"):
        decode_design(token)


def test_a_lone_surrogate_or_a_huge_integer_is_a_form_error_not_a_500():
    """A design name with a lone surrogate (it broke encode_design, so that design never
    updated) and a 400-digit integer typed into a numeric field (OverflowError)."""
    from app.designs import fields, files
    from engine import design as D
    from engine.design.presets import load_design
    jet = load_design("business-jet")
    with pytest.raises(D.SpecError, match=r"^name: .*lone surrogate"):
        D.from_dict(dict(jet, name="wing \ud800"))
    with pytest.raises(fields.DesignFileError, match="lone surrogate"):
        files.check_design(dict(jet, name="wing \ud800"))
    with pytest.raises(fields.FormError, match="is outside 60 to 600"):
        fields.number({"semispan": 10 ** 400}, "semispan")
    assert files.decode_design(files.encode_design(jet))["name"] == jet["name"]


def test_gunicorn_from_the_procfile_limits_request_lines(tmp_path):
    """The Procfile's gunicorn refuses an oversized request line before the app sees it
    (--limit-request-line) and serves an ordinary request."""
    import os
    import shlex
    import signal
    import socket
    import subprocess
    import sys
    import time
    import urllib.error
    import urllib.request
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    line = (root / "Procfile").read_text().split("web:", 1)[1].splitlines()[0].strip()   # the web line only
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    args = shlex.split(line.replace("${WEB_CONCURRENCY:-3}", "1").replace("0.0.0.0:${PORT:-8050}", f"127.0.0.1:{port}"))
    assert args[0] == "gunicorn" and "--limit-request-line" in args
    args[0] = str(Path(sys.executable).with_name("gunicorn"))
    env = dict(os.environ, STEERWING_CACHE_DIR=str(tmp_path / "cache"))
    proc = subprocess.Popen(args, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        url = f"http://127.0.0.1:{port}/"
        for _ in range(120):
            try:
                assert urllib.request.urlopen(url, timeout=5).status == 200
                break
            except (urllib.error.URLError, ConnectionError):
                time.sleep(0.25)
        else:
            pytest.fail("gunicorn did not start")
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(url + "?q=" + "a" * 10_000, timeout=5)
        assert e.value.code in (400, 414)
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=20)


def test_a_solid_of_airfoil_depth_or_with_a_grain_is_refused_clearly():
    """A solid wing with thickness 'depth' raised AttributeError in the page's form reader;
    a grain angle was silently dropped. Both are a clear 'the page cannot show it'."""
    from app.designs import form_values
    from engine.design.presets import load_design

    for change, match in ((lambda s: s.update(thickness="depth"), "full depth"),
                          (lambda s: s.update(phi=30.0), "grain angle")):
        d = load_design("henson-trapezoidal-plate")
        change(d["structure"]["solid"])
        with pytest.raises(form_values.DesignFileError, match=match):
            form_values.values_from_design(d)


@pytest.mark.parametrize("var, raw, match", [("STEERWING_PORT", "x", "expected an integer port number"),
                                              ("STEERWING_PORT", "70000", "between 1 and 65535"),
                                              ("STEERWING_MAX_REQUEST", "10", "between 65536 and 2147483648")])
def test_bad_settings_name_the_variable(monkeypatch, var, raw, match):
    from app import settings
    monkeypatch.setenv(var, raw)
    with pytest.raises(ValueError, match=f"^{var}=.*{match}"):
        settings.load()
