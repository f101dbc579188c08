"""The viewer's local web server (aiohttp): the page, its modules, and one
WebSocket for frames and events.

Safety: every HTTP and WebSocket request needs the random token (in the
URL's ?token=, then in a same-site cookie the first answer sets, as
Jupyter does), a Host header naming this server (no DNS rebinding), and
an Origin, where one is sent (always for a WebSocket), of this server.
The page is untrusted input: each message is checked against its schema
(types, ranges, sizes) before anything runs, and a bad one gets an error
reply while the server keeps serving.  No path is ever taken from the
page: Save writes the file named on the command line."""
from __future__ import annotations

import asyncio
import hmac
import json
import math
import os
import secrets
import socket
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Dict, Optional

from aiohttp import WSMsgType, web

from .. import Error
from .document import Document

STATIC = os.path.join(os.path.dirname(__file__), "static")
PAGES = {"viewer.js": "text/javascript", "colour.js": "text/javascript",
         "viewer.css": "text/css"}
COOKIE = "splinecast_token"
MAX_MESSAGE = 64 << 10  # bytes of one message from the page
BRUSHES = ("add", "sub", "smooth", "set")


class BadMessage(ValueError):
    pass


def _number(lo: float, hi: float) -> Callable:
    def check(name, v):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise BadMessage(f"{name}: a finite number")
        if not lo <= v <= hi:
            raise BadMessage(f"{name}: {v} is outside [{lo:g}, {hi:g}]")
        return float(v)
    return check


def _choice(options) -> Callable:
    def check(name, v):
        # the same type too: 1 is not True, and a list is never hashed
        if not any(type(v) is type(o) and v == o for o in options):
            raise BadMessage(f"{name}: one of {', '.join(map(str, options))}")
        return v
    return check


def _pair(lo, hi) -> Callable:
    num = _number(lo, hi)

    def check(name, v):
        if not isinstance(v, list) or len(v) != 2:
            raise BadMessage(f"{name}: two numbers")
        return (num(name, v[0]), num(name, v[1]))
    return check


def _optional(inner) -> Callable:
    def check(name, v):
        return None if v is None else inner(name, v)
    return check


# Each message type: its fields (all required unless given a default).
SCHEMAS: Dict[str, Dict[str, tuple]] = {
    "hello": {},
    "stroke_begin": {"op": (_choice(BRUSHES),), "radius": (_number(1e-6, 1e6),),
                     "amount": (_number(-1e6, 1e6),),
                     "pick": (_choice(("surface", "densest")), "surface")},
    "stamp": {"x": (_number(-1e5, 1e5),), "y": (_number(-1e5, 1e5),)},
    "stroke_end": {},
    "undo": {},
    "redo": {},
    "turn": {"yaw": (_number(-360, 360), 0.0), "pitch": (_number(-360, 360), 0.0),
             "pan": (_pair(-1e5, 1e5), (0.0, 0.0)), "zoom": (_number(1e-3, 1e3), 1.0),
             "surface": (_choice((True, False)), True)},
    "settle": {},
    "set_iso": {"iso": (_optional(_number(-1e300, 1e300)),)},
    "set_sigma": {"sigma": (_number(0, 1e300),)},
    "save": {},
}


def validate(text) -> dict:
    """The message as keyword arguments, or BadMessage naming what is wrong."""
    if not isinstance(text, str):
        raise BadMessage("messages are JSON text")
    if len(text) > MAX_MESSAGE:
        raise BadMessage(f"message of {len(text)} bytes; at most {MAX_MESSAGE}")
    try:
        msg = json.loads(text)
    except ValueError as e:
        raise BadMessage(f"not JSON: {e}") from None
    if not isinstance(msg, dict):
        raise BadMessage("a message is a JSON object")
    kind = msg.get("type")
    if not isinstance(kind, str) or kind not in SCHEMAS:
        raise BadMessage(f"type {kind!r}: one of {', '.join(SCHEMAS)}")
    mid = msg.get("id", 0)
    if isinstance(mid, bool) or not isinstance(mid, int) or not 0 <= mid < 2 ** 31:
        raise BadMessage("id: an integer in [0, 2^31)")
    schema = SCHEMAS[kind]
    extra = set(msg) - set(schema) - {"type", "id"}
    if extra:
        raise BadMessage(f"{kind}: unknown field(s) {', '.join(sorted(extra))}")
    out = {"type": kind, "id": mid}
    for name, spec in schema.items():
        if name in msg:
            out[name] = spec[0](name, msg[name])
        elif len(spec) > 1:
            out[name] = spec[1]
        else:
            raise BadMessage(f"{kind}: {name} is missing")
    return out


class Server:
    def __init__(self, doc: Document, host: str, port: int, token: Optional[str] = None,
                 loopback: bool = True):
        self.doc = doc
        self.host, self.loopback = host, loopback
        self.sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind((host, port))
        self.port = self.sock.getsockname()[1]
        self.token = token or secrets.token_urlsafe(24)
        name = f"[{host}]" if ":" in host else host
        hosts = {f"{name}:{self.port}"}
        if loopback:
            hosts |= {f"127.0.0.1:{self.port}", f"localhost:{self.port}"}
        self.hosts = hosts
        self.origins = {f"http://{h}" for h in hosts}
        self.pool = ThreadPoolExecutor(1, thread_name_prefix="splinecast-viewer")
        self.sockets = set()
        self.app = web.Application(middlewares=[self._guard])
        self.app.router.add_get("/", self._page)
        self.app.router.add_get("/static/{name}", self._static)
        self.app.router.add_get("/ws", self._ws)

    @property
    def url(self) -> str:
        name = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{name}:{self.port}/?token={self.token}"

    # -- safety -----------------------------------------------------------

    @web.middleware
    async def _guard(self, request: web.Request, handler):
        if request.host not in self.hosts:
            return web.Response(status=403, text="refused: the Host header names another server")
        given = (request.query.get("token") or request.cookies.get(COOKIE) or
                 request.headers.get("X-Splinecast-Token") or "")
        if not hmac.compare_digest(given.encode(), self.token.encode()):
            return web.Response(status=403, text="refused: a valid token is required")
        origin = request.headers.get("Origin")
        if (origin is not None or request.path == "/ws") and origin not in self.origins:
            return web.Response(status=403, text=f"refused: Origin {origin!r} is not this server")
        resp = await handler(request)
        if request.query.get("token") and not isinstance(resp, web.WebSocketResponse):
            resp.set_cookie(COOKIE, self.token, httponly=True, samesite="Strict", path="/")
        return resp

    def _headers(self, ctype: str) -> dict:
        ws = " ".join(f"ws://{h}" for h in self.hosts)
        return {"Content-Type": ctype, "Cache-Control": "no-store",
                "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer",
                "Content-Security-Policy": f"default-src 'self'; connect-src 'self' {ws}; "
                                           f"img-src 'self' blob: data:; frame-ancestors 'none'"}

    async def _page(self, request):
        with open(os.path.join(STATIC, "index.html"), "rb") as f:
            return web.Response(body=f.read(), headers=self._headers("text/html; charset=utf-8"))

    async def _static(self, request):
        name = request.match_info["name"]
        if name not in PAGES:  # a fixed list: no path from the request reaches the disk
            raise web.HTTPNotFound()
        with open(os.path.join(STATIC, name), "rb") as f:
            return web.Response(body=f.read(), headers=self._headers(PAGES[name]))

    # -- the WebSocket ----------------------------------------------------

    async def _call(self, fn, *args):
        """A library call on the library thread (one at a time, off the loop)."""
        return await asyncio.get_running_loop().run_in_executor(self.pool, fn, *args)

    async def _broadcast(self, frames, state: bool = True):
        targets = list(self.sockets)
        st = json.dumps(await self._call(self.doc.state)) if state else None
        for ws in targets:
            try:
                for f in frames:
                    await ws.send_bytes(f)
                if st:
                    await ws.send_str(st)
            except (ConnectionError, RuntimeError):
                self.sockets.discard(ws)

    async def _ws(self, request):
        ws = web.WebSocketResponse(max_msg_size=MAX_MESSAGE, heartbeat=30)
        await ws.prepare(request)
        self.sockets.add(ws)
        try:
            await self._hello(ws, 0)
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:
                    break
                if msg.type != WSMsgType.TEXT:
                    await ws.send_str(json.dumps({"type": "error", "id": None,
                                                  "error": "messages are JSON text"}))
                    continue
                try:
                    m = validate(msg.data)
                except BadMessage as e:
                    await ws.send_str(json.dumps({"type": "error", "id": None, "error": str(e)}))
                    continue
                try:
                    await self._handle(ws, m)
                except (ConnectionError, asyncio.CancelledError):
                    raise
                except Exception as e:  # noqa: BLE001 -- reported, and the server goes on
                    what = str(e) if isinstance(e, (Error, ValueError, OSError)) else repr(e)
                    await ws.send_str(json.dumps({"type": "error", "id": m["id"],
                                                  "request": m["type"], "error": what}))
        finally:
            self.sockets.discard(ws)
        return ws

    async def _hello(self, ws, mid):
        await ws.send_str(json.dumps(await self._call(self.doc.state)))
        for f in await self._call(self.doc.full_frames, mid):
            await ws.send_bytes(f)
        await ws.send_str(json.dumps({"type": "ready", "id": mid}))

    async def _handle(self, ws, m):
        d, mid, kind = self.doc, m["id"], m["type"]
        ack = {"type": "done", "id": mid, "request": kind}
        if kind == "hello":
            return await self._hello(ws, mid)
        if kind == "stroke_begin":
            await self._call(d.stroke_begin, m["op"], m["radius"], m["amount"],
                             m["pick"] == "surface")
        elif kind == "stamp":
            t = time.perf_counter()
            stamp, frames = await self._call(d.stamp, m["x"], m["y"], mid)
            await self._broadcast(frames, state=False)
            ack["applied"] = stamp is not None
            ack["server_ms"] = (time.perf_counter() - t) * 1e3
            if stamp is not None:
                ack["center"] = list(stamp.center)
        elif kind == "stroke_end":
            stamps = await self._call(d.stroke_end)
            ack["stamps"] = [{"op": s.op, "center": list(s.center), "radius": s.radius,
                              "amount": s.amount} for s in stamps]
            await self._broadcast([])
        elif kind in ("undo", "redo"):
            await self._broadcast(await self._call(d.undo, kind == "redo", mid))
        elif kind == "turn":
            await self._call(d.turn, m["yaw"], m["pitch"], m["pan"], m["zoom"])
            await ws.send_bytes(await self._call(d.preview, mid, m["surface"]))
        elif kind == "settle":
            await self._broadcast(await self._call(d.settle, mid))
        elif kind == "set_iso":
            await self._broadcast(await self._call(d.set_iso, m["iso"], mid))
        elif kind == "set_sigma":
            await self._broadcast(await self._call(d.set_sigma, m["sigma"], mid))
        elif kind == "save":
            ack["path"] = os.path.basename(await self._call(d.save))
        await ws.send_str(json.dumps(ack))

    # -- running ----------------------------------------------------------

    async def start(self) -> web.AppRunner:
        runner = web.AppRunner(self.app, access_log=None)
        await runner.setup()
        await web.SockSite(runner, self.sock).start()
        return runner

    def run(self, on_ready: Optional[Callable[[], None]] = None) -> None:
        async def main():
            runner = await self.start()
            if on_ready:
                on_ready()
            try:
                await asyncio.Event().wait()
            finally:
                await runner.cleanup()
        try:
            asyncio.run(main())
        except KeyboardInterrupt:
            print("viewer: stopped", file=sys.stderr)
        finally:
            self.pool.shutdown(wait=True)
            self.doc.close()
