"""The simulator: its HTTP API (good, bad and hostile requests), its pictures, and the page in a real browser."""

from __future__ import annotations

import asyncio
import base64
import importlib.util
import io
import os
import re
import shutil
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from starlette.testclient import TestClient

from symcompile.cli import main
from symcompile.serve import api, picture
from symcompile.serve.app import MAX_BODY, bind, create_app

ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
BROWSER_HELP = ("to run it, install Debian's chromium (apt-get install chromium) or set SYMCOMPILE_CHROMIUM "
                "to a Chromium executable; SYMCOMPILE_REQUIRE_BROWSER=1 (set by .ci/run) turns this skip "
                "into a failure")


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app())


def _png(url: str) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))))


def _is(image: np.ndarray, hex_colour: str) -> np.ndarray:
    return (image == picture.rgb8(hex_colour)).all(axis=-1)


# --- frames, pictures, probes ---------------------------------------------------------------------------

def test_frame_renders_both_pipelines_and_the_ledger(client):
    r = client.post("/api/frame", json={"size": 64, "preset": "mirror", "selftest": "hack"})
    assert r.status_code == 200
    body = r.json()
    assert body["ledger"]["pixels"] == 64 * 64 and body["ledger"]["interior_max"] <= 1e-12
    for key in ("numeric", "symbolic", "difference"):
        assert _png(body[key]["png"]).shape == (64, 64, 3)
    assert body["symbolic"]["ms"] > 0 and body["scene"]["selftest"] == "hack" and body["gain"] == 1
    assert np.array_equal(_png(body["numeric"]["png"]), _png(body["symbolic"]["png"]))


def test_box_filter_toggle_renders_both_pipelines_filtered(client):
    plain = client.post("/api/frame", json={"size": 64, "preset": "moire"}).json()
    r = client.post("/api/frame", json={"size": 64, "preset": "moire", "filter": "box"})
    assert r.status_code == 200
    body = r.json()
    assert body["filter"] == "box" and plain["filter"] == "none"
    assert body["ledger"]["interior_max"] <= 1e-12 and body["ledger"]["flips"] == 0
    assert not np.array_equal(_png(body["symbolic"]["png"]), _png(plain["symbolic"]["png"]))


def test_difference_panel_paints_what_its_caption_counts(client):
    """Acne (selftest none) makes the pipelines flip: flips are red and only flips are; rounding is on the scale."""
    body = client.post("/api/frame", json={"size": 64, "selftest": "none"}).json()
    diff, painted, flips = _png(body["difference"]["png"]), body["difference"]["painted"], body["ledger"]["flips"]
    assert flips > 0 and painted["flip"] == flips == _is(diff, picture.FLIP).sum()
    assert painted["identical"] == _is(diff, picture.IDENTICAL).sum() and painted["nan"] == 0
    assert sum(painted.values()) == 64 * 64 and not _is(diff, "#ffffff").any()
    assert painted["scale"] > 1000  # rounding differences: on the log scale, not white, not flips
    assert {c["key"] for c in body["difference"]["scale"]["classes"]} == set(painted) - {"scale"}


def test_log_colour_scale_maps_decades_to_its_anchors():
    magnitudes = np.array([[0.0, 1e-16, 1e-12, 1e-8, 1e-4, 1.0, 1e-20, 10.0, np.nan, 1e-10]])
    a = np.zeros(magnitudes.shape + (3,))
    b = a + magnitudes[..., None]
    flips = np.zeros(magnitudes.shape, dtype=bool)
    flips[0, -1] = True
    image, counts = picture.difference_image(a, b, flips)
    expected = [picture.IDENTICAL, *picture.SCALE, picture.SCALE[0], picture.SCALE[-1], picture.NAN, picture.FLIP]
    assert [tuple(int(v) for v in image[0, k]) for k in range(10)] == [picture.rgb8(c) for c in expected]
    assert counts == {"scale": 7, "identical": 1, "flip": 1, "nan": 1}
    halfway = picture.log_colours(np.array([10.0**-14]))[0]  # between the first two anchors
    assert np.allclose(halfway, np.add(picture.rgb8(picture.SCALE[0]), picture.rgb8(picture.SCALE[1])) / 2, atol=1)


def test_auto_gain_is_a_1_2_5_step_that_keeps_the_bright_end_in_range():
    rng = np.random.default_rng(7)
    term = np.zeros((40, 40, 3))
    term[:20] = rng.uniform(0.0, 0.03, (20, 40, 3))
    gain = picture.auto_gain(term, term * 0.5)
    p = np.percentile(term.max(axis=-1)[term.max(axis=-1) > 0], 99.5)
    assert gain == 20 and gain * p <= 1 < 50 * p
    assert picture.auto_gain(np.zeros((4, 4, 3))) == 1  # nothing to amplify
    assert picture.auto_gain(np.full((4, 4, 3), 3.0)) == 1  # never attenuates
    assert picture.auto_gain(np.where(term > 0.02, np.nan, term)) > 1  # NaNs (painted magenta) do not set it


def test_bounce_view_shows_the_reflected_term_at_its_gain(client):
    def frame(**extra):
        return client.post("/api/frame", json={"size": 64, "preset": "mirror", **extra}).json()

    def rgb(body, i, j):
        return np.array(client.get("/api/probe", params={"frame": body["frame"], "i": i, "j": j}).json()["rgb"]
                        ["symbolic"])

    full, flat, bounce = frame(), frame(depth=0), frame(view="bounce")
    gain, shown = bounce["gain"], _png(bounce["symbolic"]["png"])
    assert bounce["view"] == "bounce" and gain > 1
    assert shown.max() >= 128  # the gain makes the dim reflected term visible
    j, i = np.argwhere(shown.max(axis=-1) > 0)[len(np.argwhere(shown.max(axis=-1) > 0)) // 2]
    term = rgb(bounce, i, j)
    assert np.allclose(term, rgb(full, i, j) - rgb(flat, i, j), rtol=0, atol=1e-15) and term.max() > 0
    assert np.array_equal(shown[j, i], np.round(np.clip(term * gain, 0, 1) * 255))
    nothing = frame(view="bounce", depth=0)
    assert nothing["gain"] == 1 and _png(nothing["symbolic"]["png"]).max() == 0


def test_probe_decodes_chambers(client):
    fid = client.post("/api/frame", json={"size": 64}).json()["frame"]
    p = client.get("/api/probe", params={"frame": fid, "i": 32, "j": 32}).json()
    assert p["primary"]["surface"] == "sphere A" and p["primary"] == p["primary_numeric"]
    assert abs(p["x"]) < 0.05 and len(p["rgb"]["symbolic"]) == 3 and p["nan"] == {"symbolic": False, "numeric": False}
    corner = client.get("/api/probe", params={"frame": fid, "i": 0, "j": 63}).json()
    assert corner["primary"]["surface"] == "floor" and corner["primary"]["checker"] in ("positive", "negative")


def test_raw_frame_with_nans_is_answered_and_probed_without_hiding_them(client):
    r = client.post("/api/frame", json={"size": 64, "assembly": "raw"})
    assert r.status_code == 200
    body = r.json()
    diff = _png(body["difference"]["png"])
    nan = _is(diff, picture.NAN)
    painted = body["difference"]["painted"]
    assert nan.sum() == painted["nan"] > 0 and body["symbolic"]["nan_pixels"] >= painted["nan"]
    # one definition of a flip: the stats line's count is the caption's red count (raw said 39308 and 0)
    assert painted["flip"] == body["ledger"]["flips"] == _is(diff, picture.FLIP).sum() > 0
    assert body["numeric"]["nan_pixels"] == 0 and body["ledger"]["interior_max"] is None  # NaN → null
    j, i = np.argwhere(nan)[0]
    p = client.get("/api/probe", params={"frame": body["frame"], "i": i, "j": j})
    assert p.status_code == 200
    p = p.json()
    assert p["nan"] == {"symbolic": True, "numeric": False}
    assert None in p["rgb"]["symbolic"] and None not in p["rgb"]["numeric"]


# --- bad and hostile requests: always 4xx JSON naming the parameter --------------------------------------

@pytest.mark.parametrize(("body", "parameter"), [
    ({"size": 1000}, "size"), ({"size": 32}, "size"), ({"size": "big"}, "size"),
    ({"krf": 1.5}, "krf"), ({"alpha": -0.1}, "alpha"), ({"magnify": 0}, "magnify"),
    ({"cx": "nan"}, "cx"), ({"model": "lambert"}, "model"), ({"selftest": "loose"}, "selftest"),
    ({"depth": 5}, "depth"), ({"depth": 1.5}, "depth"), ({"depth": True}, "depth"), ({"preset": "x"}, "preset"),
    ({"view": "side"}, "view"), ({"assembly": "cooked"}, "assembly"), ({"bogus": 1}, "bogus"),
    ({"magnify": 1e154}, "magnify"), ({"magnify": 2e4}, "magnify"), ({"magnify": 1e-5}, "magnify"),
    ({"cx": 1e154}, "cx"), ({"cy": -1e154}, "cy"), ({"cx": 10001}, "cx"), ({"magnify": None}, "magnify"),
    ({"model": ["blinn"]}, "model"), ({"krf": {"a": 1}}, "krf"), ({"preset": 3}, "preset"),
    ({"magnify": "1_0"}, "magnify"),  # Python's float reads it as 10
    ({"filter": "gauss"}, "filter"), ({"filter": "box", "assembly": "raw"}, "filter"),
])
def test_bad_frame_requests_are_400_naming_the_parameter(client, body, parameter):
    r = client.post("/api/frame", json=body)
    assert r.status_code == 400
    assert r.json()["parameter"] == parameter and r.json()["error"].startswith(parameter + ": ")


@pytest.mark.parametrize(("raw", "parameter"), [
    (b'{"size": ' + b"9" * 400 + b"}", "size"),
    (b'{"depth": 1' + b"0" * 5000 + b"}", "depth"),  # past Python's 4300-digit int limit
    (b'{"krf": 0.' + b"5" * 400 + b"}", "krf"),
    (b'{"magnify": 1e999}', "magnify"), (b'{"magnify": Infinity}', "magnify"), (b'{"cx": -Infinity}', "cx"),
    (b'{"krf": NaN}', "krf"),
    (b'{"size": 64, "size": 128}', "size"),  # a repeated key: which one counts would be a guess
    (b"[" * 5000, "body"), (b"{" * 5000, "body"), (b'{"a": ' * 2000, "body"),
    (b'{"model": "\xff\xfe"}', "body"), (b"\xc3\x28", "body"),
    (b"{nope", "body"), (b"[1, 2]", "body"), (b'"chapter4"', "body"),
])
def test_hostile_bodies_are_400_naming_the_parameter(client, raw, parameter):
    r = client.post("/api/frame", content=raw, headers={"Content-Type": "application/json"})
    assert r.status_code == 400
    assert r.json()["parameter"] == parameter and r.json()["error"].startswith(parameter + ": ")
    assert len(r.text) < 1000  # the message quotes a bad value, it does not echo it whole


def test_parse_refuses_huge_python_numbers_by_name():
    with pytest.raises(api.RequestError, match=r"^magnify: must lie in \[0.0001, 10000\], got an integer of 401"):
        api.parse({"magnify": 10**400})


def test_bad_probes_and_repeated_query_keys(client):
    fid = client.post("/api/frame", json={"size": 64}).json()["frame"]
    for query, name in ((f"frame={fid}&i=64&j=0", "i"), (f"frame={fid}&i=0", "j"), ("frame=1000000&i=0&j=0", "frame"),
                        (f"frame={fid}&i=0&j=0&k=1", "k"), (f"frame={fid}&frame={fid}&i=0&j=0", "frame"),
                        (f"frame={fid}&i=0&j=0&j=1", "j"), (f"frame={fid}&i={'9' * 400}&j=0", "i"),
                        (f"frame={fid}&i=1e400&j=0", "i"), (f"frame={fid}&i=nan&j=0", "i"),
                        ("frame=%ff&i=0&j=0", "query")):
        r = client.get("/api/probe?" + query)
        assert r.status_code == 400 and r.json()["parameter"] == name, query
    r = client.get("/api/render.png?size=64&size=128")
    assert r.status_code == 400 and r.json()["parameter"] == "size"


def test_unknown_routes_and_wrong_methods_are_json(client):
    for path in ("/nope", "/api/nope", "/static/nope.js"):
        r = client.get(path)
        assert r.status_code == 404 and r.json()["parameter"] == "path" and path in r.json()["error"]
    for method, path, allowed in (("GET", "/api/frame", "POST"), ("POST", "/api/probe", "GET"),
                                  ("DELETE", "/", "GET")):
        r = client.request(method, path)
        assert r.status_code == 405 and r.json()["parameter"] == "method" and allowed in r.headers["allow"]
        assert r.json()["error"].startswith(f"method: {method} is not allowed on {path}")


def _asgi_post(app, receive, headers: list[tuple[bytes, bytes]]) -> list[dict]:
    sent: list[dict] = []

    async def send(message: dict) -> None:
        sent.append(message)

    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1", "method": "POST",
             "scheme": "http", "path": "/api/frame", "raw_path": b"/api/frame", "query_string": b"",
             "root_path": "", "headers": [(b"content-type", b"application/json"), *headers],
             "client": ("127.0.0.1", 1), "server": ("127.0.0.1", 80)}
    asyncio.run(app(scope, receive, send))
    return sent


def test_body_limit_is_enforced_while_the_body_is_read():
    """A body that never ends: the app must answer 413 after at most the limit plus one chunk."""
    chunk, pulled = b" " * 1024, 0

    async def endless() -> dict:
        nonlocal pulled
        pulled += len(chunk)
        assert pulled < 2**20, "the app kept reading past 1 MiB"
        return {"type": "http.request", "body": chunk, "more_body": True}

    sent = _asgi_post(create_app(), endless, [])
    assert sent[0]["status"] == 413 and b'"parameter":"body"' in sent[1]["body"]
    assert MAX_BODY < pulled <= MAX_BODY + len(chunk)

    pulled = 0
    sent = _asgi_post(create_app(), endless, [(b"content-length", b"1000000000")])
    assert sent[0]["status"] == 413 and pulled == 0  # a declared length over the limit: nothing read


@pytest.fixture(scope="module")
def server():
    import uvicorn

    sock = bind("127.0.0.1", 0)  # the CLI's own bind-then-serve path
    port = sock.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(create_app(), log_level="warning"))
    thread = threading.Thread(target=srv.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not srv.started:
        assert time.monotonic() < deadline, "server did not start"
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}/"
    srv.should_exit = True
    thread.join(10)
    sock.close()


def test_body_limit_over_the_wire(server):
    """Over a real connection: a chunked body whose end never comes is refused once it passes the limit."""
    port = int(server.rstrip("/").rsplit(":", 1)[1])
    with socket.create_connection(("127.0.0.1", port), timeout=20) as s:  # the timeout only stops a hang
        s.sendall(b"POST /api/frame HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
                  b"Transfer-Encoding: chunked\r\n\r\n")
        size = MAX_BODY + 4096
        s.sendall(f"{size:x}\r\n".encode() + b" " * size + b"\r\n")  # … and never the terminating chunk
        reply = b""
        while b"\r\n\r\n" not in reply or not reply.rstrip().endswith(b"}"):
            data = s.recv(65536)
            if not data:
                break
            reply += data
    assert reply.startswith(b"HTTP/1.1 413") and b'"parameter":"body"' in reply


def test_favicon_and_page_are_served_offline(client):
    page = client.get("/").text
    assert 'id="numeric"' in page and 'id="symbolic"' in page and 'id="difference"' in page
    assert "http" not in page.replace("http-equiv", "")  # no CDN: everything is local
    icon = re.search(r'<link rel="icon" href="([^"]+)"', page).group(1)
    for path in ("/favicon.ico", icon):
        r = client.get(path)
        assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml")
    assert client.get("/static/app.js").status_code == 200


def test_render_png_and_presets(client):
    r = client.get("/api/render.png", params={"pipeline": "numeric", "size": 64, "preset": "moire"})
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    assert float(r.headers["x-render-ms"]) > 0
    assert client.get("/api/render.png", params={"pipeline": "gpu"}).json()["parameter"] == "pipeline"
    r = client.get("/api/render.png", params={"pipeline": "numeric", "assembly": "raw"})
    assert r.status_code == 400 and r.json()["parameter"] == "assembly"
    presets = client.get("/api/presets").json()
    assert presets["mirror"]["R2"] == 0.5 and set(presets) == {"chapter4", "mirror", "moire"}


def test_serve_on_a_port_in_use_fails_in_one_line_before_any_url(capsys):
    with socket.create_server(("127.0.0.1", 0)) as busy:
        port = busy.getsockname()[1]
        assert main(["serve", "--port", str(port)]) == 1
    out, err = capsys.readouterr()
    assert out == ""  # no URL printed for a server that never ran
    assert err.count("\n") == 1 and err.startswith(f"symcompile: error: --port: cannot listen on 127.0.0.1:{port}")


# --- the page in headless Chromium --------------------------------------------------------------------

def chromium_or_skip() -> str:
    """The Chromium to drive, or a skip saying how to get one (a failure when SYMCOMPILE_REQUIRE_BROWSER=1)."""
    path = os.environ.get("SYMCOMPILE_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        problem = "no chromium on PATH"
    elif not (os.path.isfile(path) and os.access(path, os.X_OK)):
        problem = f"{path} is not an executable file"
    elif importlib.util.find_spec("playwright") is None:
        problem = "playwright is not installed (pip install -e '.[test]')"
    else:
        return path
    message = f"headless-Chromium test not run: {problem}; {BROWSER_HELP}"
    if os.environ.get("SYMCOMPILE_REQUIRE_BROWSER", "") not in ("", "0"):
        pytest.fail(message)
    pytest.skip(message)


def test_missing_chromium_skips_with_how_to_enable_or_fails_when_required(monkeypatch, tmp_path):
    monkeypatch.setenv("SYMCOMPILE_CHROMIUM", str(tmp_path / "no-such-chromium"))
    monkeypatch.delenv("SYMCOMPILE_REQUIRE_BROWSER", raising=False)
    with pytest.raises(pytest.skip.Exception, match="apt-get install chromium.*SYMCOMPILE_CHROMIUM"):
        chromium_or_skip()
    monkeypatch.setenv("SYMCOMPILE_REQUIRE_BROWSER", "1")
    with pytest.raises(pytest.fail.Exception, match="no-such-chromium is not an executable"):
        chromium_or_skip()


def _wait_for_frame_after(page, frame: int) -> int:
    page.wait_for_function(f"Number(document.body.dataset.frame) > {frame} && document.body.dataset.state === 'ready'",
                           timeout=30000)
    return int(page.evaluate("document.body.dataset.frame"))


def _change(page, selector: str, value: str) -> None:
    page.fill(selector, value)
    page.dispatch_event(selector, "change")


def _digest(page, canvas: str) -> int:
    return page.eval_on_selector(f"#{canvas}", """c => {
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let h = 0; for (let k = 0; k < d.length; k++) h = (h * 31 + d[k]) | 0; return h; }""")


def _count_colour(page, canvas: str, hex_colour: str) -> int:
    return page.eval_on_selector(f"#{canvas}", """(c, [r, g, b]) => {
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0; for (let k = 0; k < d.length; k += 4) n += d[k] === r && d[k + 1] === g && d[k + 2] === b;
        return n; }""", list(picture.rgb8(hex_colour)))


def _drive_the_page(page, url: str, screenshot: Path) -> None:
    failed: list[tuple[int, str]] = []
    page.on("response", lambda r: failed.append((r.status, r.url)) if r.status >= 400 else None)
    page.goto(url)
    frame = _wait_for_frame_after(page, 0)
    assert float(page.inner_text("#interior")) <= 1e-12 and page.inner_text("#flips").split()[0].isdigit()
    assert page.inner_text("#t-symbolic").endswith("ms") and page.inner_text("#status") == ""

    # the difference panel: a log colour bar 1e-16 … 1, and a caption that counts what is painted
    ticks = page.locator("#colourbar-ticks span").all_inner_texts()
    assert ticks == ["≤1e-16", "1e-12", "1e-8", "1e-4", "≥1"]
    gradient = page.eval_on_selector("#colourbar-gradient", "e => getComputedStyle(e).backgroundImage")
    assert all("rgb({}, {}, {})".format(*picture.rgb8(c)) in gradient for c in picture.SCALE)
    assert _count_colour(page, "difference", "#ffffff") == 0
    before = {c: _digest(page, c) for c in ("numeric", "symbolic")}

    page.select_option("#selftest", "none")  # acne: the pipelines flip on hundreds of pixels
    frame = _wait_for_frame_after(page, frame)
    flips = int(page.inner_text("#flips").split()[0])
    caption = page.inner_text("#cap-difference")
    assert flips > 0 and _count_colour(page, "difference", picture.FLIP) == flips
    assert f"red = branch flip ({flips} px)" in caption and "log colour scale 1e-16 … 1" in caption
    identical = int(re.search(r"black = identical \((\d+) px\)", caption).group(1))
    assert _count_colour(page, "difference", picture.IDENTICAL) == identical

    page.eval_on_selector("#krf", "e => { e.value = '0.9'; e.dispatchEvent(new Event('change')); }")
    frame = _wait_for_frame_after(page, frame)
    page.select_option("#selftest", "hack")
    frame = _wait_for_frame_after(page, frame)
    assert all(before[c] != _digest(page, c) for c in before)
    float(page.inner_text("#interior"))  # still a number after the changes

    # the probe, and its marker on all three canvases at the probed pixel
    page.hover("#symbolic", position={"x": 160, "y": 160})
    page.wait_for_function("document.getElementById('probe').textContent.startsWith('pixel (')", timeout=10000)
    probe = page.inner_text("#probe")
    assert "sphere A" in probe and "reflected chamber" in probe and "world (x, y)" in probe
    i, j = (int(v) for v in re.match(r"pixel \((\d+), (\d+)\)", probe).groups())
    box, marker = page.locator("#symbolic").bounding_box(), page.locator(".marker").nth(1).bounding_box()
    pixel = box["width"] / 256
    assert page.locator(".marker:visible").count() == 3
    assert abs(i - 160 / pixel) <= 1 and abs(j - 160 / pixel) <= 1  # mouse events land on whole CSS pixels
    assert abs(marker["x"] + marker["width"] / 2 - (box["x"] + (i + 0.5) * pixel)) < 1
    assert abs(marker["y"] + marker["height"] / 2 - (box["y"] + (j + 0.5) * pixel)) < 1

    # bounce only: a new frame clears the probe; the automatic gain is shown
    page.check("#bounce")
    frame = _wait_for_frame_after(page, frame)
    assert page.inner_text("#probe").startswith("hover the canvases") and page.locator(".marker:visible").count() == 0
    gain = re.fullmatch(r"gain ×(\d+(?:\.\d+)?)", page.inner_text("#gain"))
    assert gain and float(gain.group(1)) > 1 and f"gain ×{gain.group(1)}" in page.inner_text("#cap-symbolic")

    # errors are shown, never a stuck "rendering…": an emptied field (not sent as 0), then the server's rule
    _change(page, "#magnify", "")
    page.wait_for_function("document.body.dataset.state === 'error'", timeout=10000)
    assert page.inner_text("#status") == "error: magnify: is empty — enter a number"
    assert page.get_attribute("#magnify", "aria-invalid") == "true"
    _change(page, "#magnify", "100000")
    page.wait_for_function("document.getElementById('status').textContent.includes('must lie')", timeout=30000)
    assert page.inner_text("#status") == "error: magnify: must lie in [0.0001, 10000], got 100000"
    assert int(page.evaluate("document.body.dataset.frame")) == frame  # the last good frame stays
    _change(page, "#magnify", "1")
    frame = _wait_for_frame_after(page, frame)
    assert page.inner_text("#status") == "" and page.get_attribute("#magnify", "aria-invalid") is None

    # the picture for the README: the mirror preset, full view, a probe where the floor reflects sphere B
    page.uncheck("#bounce")
    frame = _wait_for_frame_after(page, frame)
    page.select_option("#preset", "mirror")
    frame = _wait_for_frame_after(page, frame)
    page.hover("#symbolic", position={"x": 192.5 * pixel, "y": 128.5 * pixel})
    page.wait_for_function("document.getElementById('probe').textContent.startsWith('pixel (')", timeout=10000)
    assert re.search(r"primary chamber: +floor.*\nreflected chamber: sphere B", page.inner_text("#probe"))
    icon = page.evaluate("fetch(document.querySelector('link[rel=icon]').href).then(r => r.status)")
    assert icon == 200
    assert [(status, u.rsplit("/", 1)[1]) for status, u in failed] == [(400, "frame")]  # only the magnify refusal
    screenshot.parent.mkdir(exist_ok=True)
    page.screenshot(path=str(screenshot), full_page=True)


def test_page_in_headless_chromium(server):
    chromium = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        try:
            _drive_the_page(browser.new_page(viewport={"width": 1120, "height": 900}), server,
                            ARTIFACTS / "simulator.png")
        finally:
            browser.close()
    assert (ARTIFACTS / "simulator.png").stat().st_size > 10_000
