"""The simulator's HTTP layer (starlette): static page + JSON API; `serve()` runs uvicorn.

API — every error is JSON `{"error": "<parameter>: <rule>", "parameter": ...}`: 400 for a bad
parameter, 404 for an unknown route (parameter "path"), 405 for a wrong method ("method"), 413 for
a body over MAX_BODY bytes ("body", refused while it is read: a client cannot make the server
buffer more than MAX_BODY plus one chunk).
  POST /api/frame     {preset, model, selftest, depth, size, krf, alpha, magnify, cx, cy, view, assembly}
                      → both pipelines as PNG data URLs, their |difference| on a log scale, the
                        ledger, timings, the bounce view's display gain
  GET  /api/probe     ?frame=ID&i=COL&j=ROW → world (x, y), both chambers decoded, both RGB triples
  GET  /api/render.png ?pipeline=symbolic|numeric&<frame parameters> → one PNG (X-Render-Ms header)
  GET  /api/presets   → the presets' parameters
"""

from __future__ import annotations

import os
import socket
from pathlib import Path

import numpy as np
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from symcompile import render, render_numeric
from symcompile.images import png_bytes
from symcompile.serve import api, params

STATIC = Path(__file__).with_name("static")
MAX_BODY = 16_384  # bytes; a frame request is a few hundred


def _error_response(err: params.RequestError) -> JSONResponse:
    headers = {"Connection": "close"} if err.status == 413 else None  # the rest of the body stays unread
    return JSONResponse({"error": str(err), "parameter": err.parameter}, status_code=err.status, headers=headers)


async def _request_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, params.RequestError)
    return _error_response(exc)


async def _http_error(request: Request, exc: Exception) -> Response:
    """Starlette's own 404/405 (routing, static files) as the API's JSON errors."""
    assert isinstance(exc, HTTPException)
    path, method = request.url.path, request.method
    if exc.status_code == 404:
        err = params.RequestError("path", f"no such page or endpoint: {params.shown(path)}", 404)
    elif exc.status_code == 405:
        allowed = (exc.headers or {}).get("Allow", "")
        err = params.RequestError("method", f"{method} is not allowed on {path} (allowed: {allowed})", 405)
    else:
        err = params.RequestError("request", str(exc.detail), exc.status_code)
    response = _error_response(err)
    response.headers.update({k: v for k, v in (exc.headers or {}).items() if k.lower() == "allow"})
    return response


async def read_body(request: Request, limit: int = MAX_BODY) -> bytes:
    """The body, refused with 413 as soon as it is known to exceed `limit` (declared or streamed)."""
    too_large = params.RequestError("body", f"must be at most {limit} bytes", 413)
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > limit:
        raise too_large
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > limit:
            raise too_large
    return bytes(body)


def create_app() -> Starlette:
    store = api.FrameStore()

    async def frame(request: Request) -> Response:
        req = api.parse(params.json_object(await read_body(request)))
        return JSONResponse(await run_in_threadpool(api.render_frame, req, store))

    def probe(request: Request) -> Response:
        return JSONResponse(api.probe(store, params.query(request.scope["query_string"])))

    def render_png(request: Request) -> Response:
        query = params.query(request.scope["query_string"])
        pipeline = params.choice("pipeline", query.pop("pipeline", "symbolic"), ("symbolic", "numeric"))
        req = api.parse(query)
        if pipeline == "numeric":
            if req.assembly != "regularized":
                raise params.RequestError("assembly", "the numeric pipeline has only 'regularized' (raw is "
                                                      "the symbolic kernel's NaN pitfall)")
            out = render_numeric(req.scene, req.size, req.size, filter=req.filter)
        else:
            out = render(req.scene, req.size, req.size, assembly=req.assembly, filter=req.filter)
        return Response(png_bytes(np.clip(out.radiance, 0, 1)), media_type="image/png",
                        headers={"X-Render-Ms": f"{out.seconds * 1e3:.3f}"})

    def presets(request: Request) -> Response:
        params.query(request.scope["query_string"])
        return JSONResponse(api.presets())

    def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html")

    def favicon(request: Request) -> Response:
        return FileResponse(STATIC / "favicon.svg", media_type="image/svg+xml")

    routes = [
        Route("/", index),
        Route("/favicon.ico", favicon),
        Route("/api/frame", frame, methods=["POST"]),
        Route("/api/probe", probe),
        Route("/api/render.png", render_png),
        Route("/api/presets", presets),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return Starlette(routes=routes, exception_handlers={HTTPException: _http_error,
                                                         params.RequestError: _request_error,
                                                         Exception: _internal_error})


async def _internal_error(request: Request, exc: Exception) -> Response:
    """A bug, not a bad request: still a 500 (and logged by starlette), but JSON the page can show."""
    return JSONResponse({"error": f"internal error: {type(exc).__name__}: {exc}", "parameter": None},
                        status_code=500)


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on host:port, or a ValueError naming --host/--port (port in use, no permission)."""
    try:
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
    except socket.gaierror as err:
        raise ValueError(f"--host: cannot resolve {host!r} ({err.strerror})") from None
    try:
        return socket.create_server((host, port), family=family)
    except OSError as err:
        reason = os.strerror(err.errno) if err.errno else str(err)  # create_server's own text repeats the address
        raise ValueError(f"--port: cannot listen on {host}:{port} ({reason})") from None


def serve(host: str = "127.0.0.1", port: int = 8765) -> None:
    """Bind first, then print the URL (so a port in use fails before any URL is shown), then serve."""
    import uvicorn

    sock = bind(host, port)
    bound_port = sock.getsockname()[1]
    shown_host = f"[{host}]" if ":" in host else host
    print(f"symcompile simulator: http://{shown_host}:{bound_port}/", flush=True)
    server = uvicorn.Server(uvicorn.Config(create_app(), log_level="warning"))
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
