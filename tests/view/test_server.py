"""The live view's server without a browser (issue 14): API, Host/Origin checks, beyond loopback."""

from __future__ import annotations

import json
import urllib.error
import urllib.request

import pytest

from auranav.errors import InputError
from auranav.view.live_view import LiveView
from auranav.view.server import ViewServer, read_credentials


def request(view: LiveView, path: str, *, body: dict | None = None, headers: dict | None = None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(view.url.rstrip("/") + path, data=data, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=60) as response:
            return response.status, response.headers, response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.headers, error.read()


def test_issue_14_api_and_guards(live_view: LiveView) -> None:
    status, headers, page = request(live_view, "/")
    assert status == 200 and b'<canvas id="map"' in page
    assert "default-src 'self'" in headers["Content-Security-Policy"]
    status, _, body = request(live_view, "/api/scene")
    scene = json.loads(body)
    assert [r["name"] for r in scene["robots"]] == ["amiro1", "amiro2"]
    assert scene["clock"]["controls"] is True
    assert "move_robot" in scene["gains"]["amiro1"]
    status, headers, png = request(live_view, "/api/map.png")
    assert status == 200 and png.startswith(b"\x89PNG")
    # a bad station: 422 with the one line of auranav order
    status, _, body = request(live_view, "/api/orders", body={"robot": "amiro2", "station": "x"})
    answer = json.loads(body)
    assert status == 422 and answer["line"].startswith("order 2 amiro2 -> x: failed: unknown")
    status, _, body = request(live_view, "/api/orders", body={"robot": "", "station": "Testing"})
    assert status == 400 and json.loads(body)["error"] == "robot: expected a robot name"
    # pause and step (simulated time moves by the step only)
    status, _, body = request(live_view, "/api/control", body={"action": "pause"})
    assert status == 200 and json.loads(body)["paused"] is True
    status, _, body = request(live_view, "/api/control", body={"action": "warp"})
    assert status == 400 and "unknown control 'warp'" in json.loads(body)["error"]
    status, _, body = request(live_view, "/api/control", body={"action": "speed", "value": 1e6})
    assert status == 400 and "speed must be in (0, 100]" in json.loads(body)["error"]
    # another site's page, and a DNS-rebound host name, are refused
    status, _, body = request(
        live_view,
        "/api/orders",
        body={"robot": "amiro2", "station": "Testing"},
        headers={"Origin": "http://evil.example"},
    )
    assert status == 403 and "origin 'http://evil.example'" in json.loads(body)["error"]
    status, _, body = request(live_view, "/api/scene", headers={"Host": "evil.example:80"})
    assert status == 403 and "is not this server" in json.loads(body)["error"]
    own = live_view.url.rstrip("/")
    status, _, _ = request(live_view, "/api/frame", headers={"Origin": own})
    assert status == 200
    frame = json.loads(request(live_view, "/api/frame")[2])
    assert {r["name"] for r in frame["robots"]} == {"amiro1", "amiro2"}


def test_issue_14_beyond_loopback_needs_https_and_credentials(tmp_path) -> None:
    feed = object()  # refused before the feed is used
    with pytest.raises(InputError, match="beyond loopback"):
        ViewServer(feed, host="0.0.0.0", port=0)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="beyond loopback"):
        ViewServer(feed, host="192.168.1.5", credentials={"a": "b"})  # type: ignore[arg-type]
    file = tmp_path / "users"
    file.write_text("# hub users\nfleet:secret\n")
    assert read_credentials(file) == {"fleet": "secret"}
    file.write_text("nobody\n")
    with pytest.raises(InputError, match="line 1: expected user:password"):
        read_credentials(file)


def test_issue_14_an_order_submitted_from_the_page_can_be_cancelled(live_view: LiveView) -> None:
    status, _, body = request(live_view, "/api/control", body={"action": "pause"})
    assert status == 200 and json.loads(body)["paused"] is True
    order = {"robot": "amiro2", "station": "Testing"}
    status, _, body = request(live_view, "/api/orders", body=order)
    submitted = json.loads(body)
    assert status == 200, submitted
    order_id = submitted["order"]["order_id"]
    status, _, body = request(live_view, f"/api/orders/{order_id}/cancel", body={})
    cancelled = json.loads(body)
    assert status == 200 and cancelled["order"]["status"] == "cancelled", cancelled
    assert f"order {order_id} amiro2 -> Testing: cancelled" in cancelled["line"]
    # cancelling again changes nothing; an unknown or malformed id is one line
    status, _, body = request(live_view, f"/api/orders/{order_id}/cancel", body={})
    assert status == 200 and json.loads(body)["order"]["status"] == "cancelled"
    status, _, body = request(live_view, "/api/orders/999/cancel", body={})
    assert status == 400 and "999" in json.loads(body)["error"]
    status, _, body = request(live_view, "/api/orders/x1/cancel", body={})
    assert status == 400 and "order id must be a number, got 'x1'" in json.loads(body)["error"]
