"""The simulator: its HTTP API (good and bad requests) and the page in a real browser."""

from __future__ import annotations

import base64
import io
import shutil
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from starlette.testclient import TestClient

from symcompile.serve.app import create_app

ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app())


def _png(url: str) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))))


def test_frame_renders_both_pipelines_and_the_ledger(client):
    r = client.post("/api/frame", json={"size": 64, "preset": "mirror", "selftest": "hack"})
    assert r.status_code == 200
    body = r.json()
    assert body["ledger"]["pixels"] == 64 * 64 and body["ledger"]["interior_max"] <= 1e-12
    for key in ("numeric", "symbolic", "difference"):
        assert _png(body[key]["png"]).shape == (64, 64, 3)
    assert body["symbolic"]["ms"] > 0 and body["scene"]["selftest"] == "hack"
    assert np.array_equal(_png(body["numeric"]["png"]), _png(body["symbolic"]["png"]))


def test_bounce_view_shows_the_reflected_term_alone(client):
    full = _png(client.post("/api/frame", json={"size": 64}).json()["symbolic"]["png"])
    bounce = _png(client.post("/api/frame", json={"size": 64, "view": "bounce"}).json()["symbolic"]["png"])
    assert bounce.mean() < full.mean() / 3
    flat = _png(client.post("/api/frame", json={"size": 64, "view": "bounce", "depth": 0}).json()["symbolic"]["png"])
    assert flat.max() == 0


def test_probe_decodes_chambers(client):
    fid = client.post("/api/frame", json={"size": 64}).json()["frame"]
    p = client.get("/api/probe", params={"frame": fid, "i": 32, "j": 32}).json()
    assert p["primary"]["surface"] == "sphere A" and p["primary"] == p["primary_numeric"]
    assert abs(p["x"]) < 0.05 and len(p["rgb"]["symbolic"]) == 3
    corner = client.get("/api/probe", params={"frame": fid, "i": 0, "j": 63}).json()
    assert corner["primary"]["surface"] == "floor" and corner["primary"]["checker"] in ("positive", "negative")


@pytest.mark.parametrize(("body", "parameter"), [
    ({"size": 1000}, "size"), ({"size": 32}, "size"), ({"size": "big"}, "size"),
    ({"krf": 1.5}, "krf"), ({"alpha": -0.1}, "alpha"), ({"magnify": 0}, "magnify"),
    ({"cx": "nan"}, "cx"), ({"model": "lambert"}, "model"), ({"selftest": "loose"}, "selftest"),
    ({"depth": 5}, "depth"), ({"depth": 1.5}, "depth"), ({"preset": "x"}, "preset"),
    ({"view": "side"}, "view"), ({"bogus": 1}, "bogus"),
])
def test_bad_frame_requests_are_400_naming_the_parameter(client, body, parameter):
    r = client.post("/api/frame", json=body)
    assert r.status_code == 400
    assert r.json()["parameter"] == parameter and r.json()["error"].startswith(parameter)


def test_malformed_bodies_and_probes(client):
    assert client.post("/api/frame", content=b"{nope").json()["parameter"] == "body"
    assert client.post("/api/frame", content=b"[1, 2]").json()["parameter"] == "body"
    assert client.post("/api/frame", content=b" " * 20000).json()["parameter"] == "body"
    fid = client.post("/api/frame", json={"size": 64}).json()["frame"]
    for params, name in (({"frame": fid, "i": 64, "j": 0}, "i"), ({"frame": fid, "i": 0}, "j"),
                         ({"frame": 10**6, "i": 0, "j": 0}, "frame"), ({"frame": fid, "i": 0, "j": 0, "k": 1}, "k")):
        r = client.get("/api/probe", params=params)
        assert r.status_code == 400 and r.json()["parameter"] == name


def test_render_png_and_presets(client):
    r = client.get("/api/render.png", params={"pipeline": "numeric", "size": 64, "preset": "moire"})
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    assert float(r.headers["x-render-ms"]) > 0
    assert client.get("/api/render.png", params={"pipeline": "gpu"}).json()["parameter"] == "pipeline"
    presets = client.get("/api/presets").json()
    assert presets["mirror"]["R2"] == 0.5 and set(presets) == {"chapter4", "mirror", "moire"}


def test_page_and_static_files_are_served_offline(client):
    page = client.get("/").text
    assert 'id="numeric"' in page and 'id="symbolic"' in page and 'id="difference"' in page
    assert "http" not in page.replace("http-equiv", "")  # no CDN: everything is local
    assert client.get("/static/app.js").status_code == 200


@pytest.fixture(scope="module")
def server():
    import uvicorn

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(create_app(), host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not srv.started:
        assert time.monotonic() < deadline, "server did not start"
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}/"
    srv.should_exit = True
    thread.join(10)


def test_page_in_headless_chromium(server):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1120, "height": 820})
        page.goto(server)
        page.wait_for_function("Number(document.body.dataset.frame) >= 1", timeout=30000)

        def pixels(canvas: str) -> bytes:
            return page.eval_on_selector(
                f"#{canvas}", "c => Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data)")

        before = {c: pixels(c) for c in ("numeric", "symbolic")}
        ledger = page.inner_text("#interior")
        assert float(ledger) <= 1e-12 and page.inner_text("#flips").split()[0].isdigit()
        assert page.inner_text("#t-symbolic").endswith("ms")

        frame = int(page.evaluate("document.body.dataset.frame"))
        page.eval_on_selector("#krf", "e => { e.value = '0.9'; e.dispatchEvent(new Event('change')); }")
        page.wait_for_function(f"Number(document.body.dataset.frame) > {frame}", timeout=30000)
        frame = int(page.evaluate("document.body.dataset.frame"))
        page.select_option("#selftest", "hack")
        page.wait_for_function(f"Number(document.body.dataset.frame) > {frame}", timeout=30000)
        after = {c: pixels(c) for c in ("numeric", "symbolic")}
        assert all(before[c] != after[c] for c in before)
        float(page.inner_text("#interior"))  # still a number after the changes

        page.hover("#symbolic", position={"x": 160, "y": 160})
        page.wait_for_function("document.getElementById('probe').textContent.startsWith('pixel (')",
                               timeout=10000)
        probe = page.inner_text("#probe")
        assert "sphere A" in probe and "reflected chamber" in probe and "world (x, y)" in probe
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "simulator.png"), full_page=True)
        browser.close()
    assert (ARTIFACTS / "simulator.png").stat().st_size > 10_000
