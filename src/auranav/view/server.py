"""The web server of the live view: aiohttp, static page, JSON API, WebSocket push.

Routes (all under one origin):

=================================  ===============================================================
``GET /``                          the page (``view/static/index.html``, shipped in the wheel)
``GET /static/{file}``             its script and style sheet
``GET /api/scene``                 what does not change: world box, tracks, tags, robots and their
                                   colours and schema gains, whether pause/step/speed exist
``GET /api/map.png``               the map image (at most :data:`MAP_MAX_PX` wide)
``GET /api/leg?key=K``             the centre line of leg ``K`` (metres)
``GET /api/frame``                 the newest frame as JSON
``GET /api/ws``                    WebSocket: the newest frame, pushed at most ``push_hz`` times a
                                   second; a slow client gets fewer frames, never a queue
``POST /api/orders``               ``{"robot", "station"}``: submit (200 with the report and the
                                   one line of ``auranav order``; 422 with the line if it failed)
``POST /api/orders/{id}/cancel``   cancel an order
``POST /api/control``              ``{"action": pause|resume|step|speed, "value"}`` (in-process)
=================================  ===============================================================

Security: on loopback (the default, ``127.0.0.1``) every request's ``Host`` must name this
server on a loopback name and an ``Origin``, when sent, must be this server's own (so no other
site's page, nor a DNS-rebound name, can drive the fleet). Beyond loopback the server refuses to
start without HTTPS (certificate and key) and credentials (HTTP basic authentication against a
``user:password`` file, the format of the hub's zenoh credentials file); the ``Origin`` must then
be ``https://`` and the request's own host.
"""

from __future__ import annotations

import asyncio
import base64
import hmac
import io
import ipaddress
import json
import logging
import ssl
from collections.abc import Awaitable, Callable
from concurrent.futures import Future
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from aiohttp import WSMsgType, web

from auranav.errors import InputError
from auranav.planning.messages import OrderReport, OrderStatus, order_line
from auranav.scenario.fleet_frame import order_json
from auranav.view.fleet_feed import FeedError, FleetFeed
from auranav.viz.video import ROBOT_COLOURS, SCHEMA_COLOURS, content_box_m
from auranav.world.leg_key import LegKey

_log = logging.getLogger(__name__)

DEFAULT_PORT = 8765
"""Default TCP port."""
PUSH_HZ = 10.0
"""Default most frames per second pushed to one page."""
MAP_MAX_PX = 1200
"""Widest map image sent to the page, pixels."""
ANSWER_TIMEOUT_S = 10.0
"""Longest wait for the fleet's answer to a command, seconds."""
STATIC_FILES = {"index.html": "text/html", "app.js": "text/javascript", "style.css": "text/css"}
"""The page's files (package data of :mod:`auranav.view`)."""
MAX_BODY_BYTES = 4096
"""Largest request body accepted."""

Handler = Callable[[web.Request], Awaitable[web.StreamResponse]]


def is_loopback(host: str) -> bool:
    """Return whether ``host`` (a name or address) is a loopback host.

    Parameters
    ----------
    host : str
        ``localhost``, an IPv4 or IPv6 address.

    Returns
    -------
    bool
    """
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def read_credentials(path: str | Path) -> dict[str, str]:
    """Read a ``user:password`` file (one pair per line; ``#`` comments and blank lines skipped).

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    dict
        User -> password.

    Raises
    ------
    InputError
        Missing file, a line without ``:`` or no pair at all.
    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(f"credentials {file}: {error.strerror}") from None
    out: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        user, sep, password = line.partition(":")
        if not sep or not user or not password:
            raise InputError(f"credentials {file} line {number}: expected user:password")
        out[user] = password
    if not out:
        raise InputError(f"credentials {file}: no user:password line")
    return out


class ViewServer:
    """Serve the live view of a :class:`~auranav.view.fleet_feed.FleetFeed`.

    Parameters
    ----------
    feed : FleetFeed
        The fleet (started by the caller).
    host : str
        Address to listen on (loopback by default).
    port : int
        TCP port (0: any free one; :attr:`port` tells which after :meth:`start`).
    push_hz : float
        Most frames per second pushed to one page.
    tls : ssl.SSLContext or None
        HTTPS (required beyond loopback).
    credentials : dict or None
        User -> password for HTTP basic authentication (required beyond loopback).
    """

    def __init__(
        self,
        feed: FleetFeed,
        *,
        host: str = "127.0.0.1",
        port: int = DEFAULT_PORT,
        push_hz: float = PUSH_HZ,
        tls: ssl.SSLContext | None = None,
        credentials: dict[str, str] | None = None,
    ) -> None:
        if not 0 <= port <= 65535:
            raise InputError(f"port must be in 0..65535, got {port}")
        if not 0 < push_hz <= 60:
            raise InputError(f"push rate must be in (0, 60] Hz, got {push_hz}")
        self.loopback = is_loopback(host)
        if not self.loopback and (tls is None or not credentials):
            raise InputError(
                f"listening on {host} (beyond loopback) needs HTTPS (--tls-cert, --tls-key) "
                "and credentials (--credentials FILE of user:password lines)"
            )
        self.feed = feed
        self.host = host
        self.port = port
        self.push_hz = push_hz
        self.tls = tls
        self.credentials = credentials or {}
        self._runner: web.AppRunner | None = None
        self._scene_json: bytes | None = None
        self._map_png: bytes | None = None
        self._frame_cache: tuple[int, str] = (-1, "null")
        self._legs: dict[str, list[list[float]]] = {}

    # --- lifecycle ---------------------------------------------------------------------------

    @property
    def url(self) -> str:
        """The page's address."""
        scheme = "https" if self.tls is not None else "http"
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"{scheme}://{host}:{self.port}/"

    def app(self) -> web.Application:
        """Return the aiohttp application.

        Returns
        -------
        web.Application
        """
        app = web.Application(middlewares=[self._guard], client_max_size=MAX_BODY_BYTES)
        app.router.add_get("/", self._index)
        app.router.add_get("/static/{name}", self._static)
        app.router.add_get("/favicon.ico", self._no_icon)
        app.router.add_get("/api/scene", self._scene)
        app.router.add_get("/api/map.png", self._map)
        app.router.add_get("/api/leg", self._leg)
        app.router.add_get("/api/frame", self._frame)
        app.router.add_get("/api/ws", self._websocket)
        app.router.add_post("/api/orders", self._submit)
        app.router.add_post("/api/orders/{order_id}/cancel", self._cancel)
        app.router.add_post("/api/control", self._control)
        return app

    async def start(self) -> None:
        """Start listening (on the running event loop)."""
        self._runner = web.AppRunner(self.app(), access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port, ssl_context=self.tls)
        try:
            await site.start()
        except OSError as error:
            await self._runner.cleanup()
            raise InputError(
                f"cannot listen on {self.host}:{self.port}: {error.strerror}"
            ) from None
        if self.port == 0:
            server = site._server  # the bound socket tells the free port chosen
            assert server is not None
            self.port = int(server.sockets[0].getsockname()[1])  # type: ignore[attr-defined]

    async def stop(self) -> None:
        """Close every connection and stop listening."""
        if self._runner is not None:
            await self._runner.cleanup()
            self._runner = None

    # --- security ----------------------------------------------------------------------------

    def _allowed_hosts(self) -> set[str]:
        return {f"{name}:{self.port}" for name in ("127.0.0.1", "localhost", "[::1]")}

    @web.middleware
    async def _guard(self, request: web.Request, handler: Handler) -> web.StreamResponse:
        host = request.headers.get("Host", "")
        origin = request.headers.get("Origin")
        if self.loopback:
            if host not in self._allowed_hosts():
                return _refuse(403, f"host {host!r} is not this server (use {self.url})")
            if origin is not None and origin.removeprefix("http://") not in self._allowed_hosts():
                return _refuse(403, f"origin {origin!r} may not use this server")
        else:
            if not self._authorised(request.headers.get("Authorization", "")):
                response = _refuse(401, "credentials needed")
                response.headers["WWW-Authenticate"] = 'Basic realm="auranav view"'
                return response
            if origin is not None and origin != f"https://{host}":
                return _refuse(403, f"origin {origin!r} may not use this server")
        return await handler(request)

    def _authorised(self, header: str) -> bool:
        scheme, _, encoded = header.partition(" ")
        if scheme.lower() != "basic":
            return False
        try:
            user, _, password = base64.b64decode(encoded, validate=True).decode().partition(":")
        except (ValueError, UnicodeDecodeError):
            return False
        expected = self.credentials.get(user)
        return expected is not None and hmac.compare_digest(expected, password)

    # --- page and scene ----------------------------------------------------------------------

    async def _index(self, request: web.Request) -> web.StreamResponse:
        return _static_file("index.html")

    async def _no_icon(self, request: web.Request) -> web.StreamResponse:
        return web.Response(status=204)

    async def _static(self, request: web.Request) -> web.StreamResponse:
        name = request.match_info["name"]
        if name not in STATIC_FILES or name == "index.html":
            return _refuse(404, f"no file {name!r}")
        return _static_file(name)

    def scene_json(self) -> dict[str, Any]:
        """Return what the page needs once: world box, tracks, tags, robots, gains.

        Returns
        -------
        dict
        """
        scene = self.feed.scene
        world = scene.world
        box = content_box_m(world.image, world.frame)
        x0, y0 = world.frame.origin_m
        tracks = []
        for edge in scene.graph.network.edges:
            points = np.asarray(edge.points)
            step = max(1, len(points) // 200)
            kept = np.vstack([points[::step], points[-1:]])
            tracks.append(np.round(kept, 4).tolist())
        return {
            "name": scene.name,
            "world": world.name,
            "map": {
                "origin_m": [x0, y0],
                "size_m": list(world.frame.size_m),
                "url": "/api/map.png",
            },
            "box_m": list(box),
            "line_width_m": scene.graph.network.line_width_m,
            "tracks": tracks,
            "tags": [
                {"id": t.id, "x_m": t.x_m, "y_m": t.y_m, "station": t.station or ""}
                for t in world.tags
            ],
            "stations": [t.station for t in world.stations],
            "robots": [
                {"name": name, "colour": _hex(ROBOT_COLOURS[i % len(ROBOT_COLOURS)])}
                for i, name in enumerate(scene.robots)
            ],
            "schema_colours": {k: _hex(v) for k, v in SCHEMA_COLOURS.items()},
            "gains": self.feed.gains,
            "clock": self.feed.clock_state(),
        }

    async def _scene(self, request: web.Request) -> web.StreamResponse:
        if self._scene_json is None:
            self._scene_json = json.dumps(self.scene_json()).encode()
        data = json.loads(self._scene_json)
        data["clock"] = self.feed.clock_state()
        return web.json_response(data)

    async def _map(self, request: web.Request) -> web.StreamResponse:
        if self._map_png is None:
            from PIL import Image

            image = Image.fromarray(self.feed.scene.world.image)
            if image.width > MAP_MAX_PX:
                height = max(1, round(image.height * MAP_MAX_PX / image.width))
                image = image.resize((MAP_MAX_PX, height), Image.Resampling.BOX)
            out = io.BytesIO()
            image.save(out, format="PNG")
            self._map_png = out.getvalue()
        return web.Response(body=self._map_png, content_type="image/png")

    async def _leg(self, request: web.Request) -> web.StreamResponse:
        key = request.query.get("key", "")
        found = self._legs.get(key)
        if found is None:
            try:
                LegKey.parse(key)
                points = self.feed.scene.leg_polyline(key)
            except (InputError, ValueError, KeyError) as error:
                return _refuse(400, f"bad leg key {key[:80]!r}: {error}")
            step = max(1, len(points) // 300)
            found = np.round(np.vstack([points[::step], points[-1:]]), 4).tolist()
            self._legs[key] = found
        return web.json_response({"key": key, "points_m": found})

    # --- frames ------------------------------------------------------------------------------

    def frame_text(self) -> str:
        """Return the newest frame as JSON text (built once per frame, shared by every page).

        Returns
        -------
        str
        """
        version = self.feed.version
        if self._frame_cache[0] != version:
            frame = self.feed.frame
            payload: dict[str, Any] = frame.to_json() if frame is not None else {"robots": []}
            payload["clock"] = self.feed.clock_state()
            payload["error"] = self.feed.error
            self._frame_cache = (version, json.dumps(payload))
        return self._frame_cache[1]

    async def _frame(self, request: web.Request) -> web.StreamResponse:
        return web.Response(text=self.frame_text(), content_type="application/json")

    async def _websocket(self, request: web.Request) -> web.StreamResponse:
        ws = web.WebSocketResponse(heartbeat=20.0, max_msg_size=MAX_BODY_BYTES)
        await ws.prepare(request)
        reader = asyncio.create_task(_drain(ws))
        period = 1.0 / self.push_hz
        sent = -1
        try:
            while not ws.closed and not reader.done():
                version = self.feed.version
                if version != sent:
                    # only the newest frame is ever sent: frames that came meanwhile are dropped
                    await asyncio.wait_for(ws.send_str(self.frame_text()), timeout=10.0)
                    sent = version
                await asyncio.sleep(period)
        except (TimeoutError, ConnectionError):
            pass
        finally:
            reader.cancel()
            await ws.close()
        return ws

    # --- commands ----------------------------------------------------------------------------

    async def _body(self, request: web.Request) -> dict[str, Any]:
        try:
            body = await request.json()
        except (ValueError, UnicodeDecodeError):
            raise FeedError("the request body must be a JSON object") from None
        if not isinstance(body, dict):
            raise FeedError("the request body must be a JSON object")
        return body

    async def _answer(self, future: Future[Any]) -> Any:
        try:
            return await asyncio.wait_for(asyncio.wrap_future(future), ANSWER_TIMEOUT_S)
        except TimeoutError:
            raise FeedError("no answer from the fleet in time") from None

    async def _submit(self, request: web.Request) -> web.StreamResponse:
        try:
            body = await self._body(request)
            robot, station = body.get("robot"), body.get("station")
            if not isinstance(robot, str) or not robot.strip():
                raise FeedError("robot: expected a robot name")
            if not isinstance(station, str) or not station.strip():
                raise FeedError("station: expected a station name or tag id")
            report: OrderReport = await self._answer(
                self.feed.submit(robot.strip(), station.strip())
            )
        except FeedError as error:
            return _refuse(400, str(error))
        return _report(report)

    async def _cancel(self, request: web.Request) -> web.StreamResponse:
        text = request.match_info["order_id"]
        try:
            if not text.isdigit():
                raise FeedError(f"order id must be a number, got {text!r}")
            report: OrderReport = await self._answer(self.feed.cancel(int(text)))
        except FeedError as error:
            return _refuse(400, str(error))
        return _report(report)

    async def _control(self, request: web.Request) -> web.StreamResponse:
        try:
            body = await self._body(request)
            action, value = body.get("action"), body.get("value")
            if not isinstance(action, str):
                raise FeedError("action: expected pause, resume, step or speed")
            if value is not None and not isinstance(value, int | float):
                raise FeedError(f"value must be a number, got {value!r}")
            state = await self._answer(
                self.feed.control(action, None if value is None else float(value))
            )
        except FeedError as error:
            return _refuse(400, str(error))
        return web.json_response(state)


def _hex(rgb: tuple[int, int, int]) -> str:
    return "#" + "".join(f"{c:02x}" for c in rgb)


def _report(report: OrderReport) -> web.StreamResponse:
    status = 422 if report.status is OrderStatus.FAILED else 200
    return web.json_response(
        {"ok": status == 200, "line": order_line(report), "order": order_json(report)},
        status=status,
    )


def _refuse(status: int, text: str) -> web.Response:
    return web.json_response({"ok": False, "error": text}, status=status)


def _static_file(name: str) -> web.Response:
    data = resources.files("auranav.view").joinpath("static", name).read_bytes()
    response = web.Response(body=data, content_type=STATIC_FILES[name])
    response.headers["Cache-Control"] = "no-cache"
    response.headers["Content-Security-Policy"] = (
        "default-src 'self'; img-src 'self' data:; connect-src 'self'; frame-ancestors 'none'"
    )
    response.headers["X-Frame-Options"] = "DENY"
    return response


async def _drain(ws: web.WebSocketResponse) -> None:
    """Read (and ignore) what the page sends until it closes."""
    async for message in ws:
        if message.type in (WSMsgType.CLOSE, WSMsgType.ERROR):
            return


def tls_context(cert: str | Path, key: str | Path) -> ssl.SSLContext:
    """Return the server's HTTPS context.

    Parameters
    ----------
    cert, key : str or Path
        PEM certificate (chain) and private key.

    Returns
    -------
    ssl.SSLContext

    Raises
    ------
    InputError
        Unreadable or mismatched files.
    """
    context = ssl.create_default_context(ssl.Purpose.CLIENT_AUTH)
    try:
        context.load_cert_chain(str(cert), str(key))
    except (OSError, ssl.SSLError) as error:
        raise InputError(f"TLS certificate {cert} / key {key}: {error}") from None
    return context


async def serve_until_stopped(server: ViewServer, stopped: Callable[[], bool]) -> None:
    """Serve until ``stopped()`` turns true (checked every 0.2 s).

    Parameters
    ----------
    server : ViewServer
        The server (started here, stopped at the end).
    stopped : callable
        The stop condition.
    """
    await server.start()
    try:
        while not stopped():
            await asyncio.sleep(0.2)
    finally:
        await server.stop()
