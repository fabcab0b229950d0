"""The simulator's HTTP layer (starlette): static page + JSON API; `serve()` runs uvicorn.

API (all JSON errors are HTTP 400 `{"error": ..., "parameter": ...}`):
  POST /api/frame     {preset, model, selftest, depth, size, krf, alpha, magnify, cx, cy, view}
                      → both pipelines as PNG data URLs, their |difference|·1e15, the ledger, timings
  GET  /api/probe     ?frame=ID&i=COL&j=ROW → world (x, y), both chambers decoded, both RGB triples
  GET  /api/render.png ?pipeline=symbolic|numeric&<frame parameters> → one PNG (X-Render-Ms header)
  GET  /api/presets   → the presets' parameters
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from symcompile import render, render_numeric
from symcompile.images import png_bytes
from symcompile.serve import api

STATIC = Path(__file__).with_name("static")
MAX_BODY = 16_384  # bytes; a frame request is a few hundred


def _error(err: api.RequestError) -> JSONResponse:
    return JSONResponse({"error": str(err), "parameter": err.parameter}, status_code=400)


def create_app() -> Starlette:
    store = api.FrameStore()

    async def frame(request: Request) -> Response:
        body = await request.body()
        if len(body) > MAX_BODY:
            return _error(api.RequestError("body", f"must be at most {MAX_BODY} bytes"))
        try:
            params = json.loads(body or b"{}")
        except json.JSONDecodeError as err:
            return _error(api.RequestError("body", f"is not JSON: {err}"))
        if not isinstance(params, dict):
            return _error(api.RequestError("body", "must be a JSON object"))
        try:
            req = api.parse(params)
        except api.RequestError as err:
            return _error(err)
        return JSONResponse(await run_in_threadpool(api.render_frame, req, store))

    def probe(request: Request) -> Response:
        try:
            return JSONResponse(api.probe(store, dict(request.query_params)))
        except api.RequestError as err:
            return _error(err)

    def render_png(request: Request) -> Response:
        params = dict(request.query_params)
        pipeline = params.pop("pipeline", "symbolic")
        try:
            if pipeline not in ("symbolic", "numeric"):
                raise api.RequestError("pipeline", f"must be 'symbolic' or 'numeric', got {pipeline!r}")
            req = api.parse(params)
        except api.RequestError as err:
            return _error(err)
        fn = render if pipeline == "symbolic" else render_numeric
        out = fn(req.scene, req.size, req.size)
        return Response(png_bytes(np.clip(out.radiance, 0, 1)), media_type="image/png",
                        headers={"X-Render-Ms": f"{out.seconds * 1e3:.3f}"})

    def presets(request: Request) -> Response:
        return JSONResponse(api.presets())

    def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html")

    routes = [
        Route("/", index),
        Route("/api/frame", frame, methods=["POST"]),
        Route("/api/probe", probe),
        Route("/api/render.png", render_png),
        Route("/api/presets", presets),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return Starlette(routes=routes)


def serve(host: str = "127.0.0.1", port: int = 8765) -> None:
    import uvicorn

    print(f"symcompile simulator: http://{host}:{port}/", flush=True)
    uvicorn.run(create_app(), host=host, port=port, log_level="warning")
