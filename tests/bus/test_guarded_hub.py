"""Issue 12: a guarded hub on loopback: TLS, user-password login and access-control rules.

The hub listens on ``tls/127.0.0.1:PORT`` with certificates made for this test run. The
simulator's user subscribes to every robot's ``cmd_vel``; amiro1's controller may publish
``amiro1/cmd_vel``, amiro2's controller only ``amiro2/cmd_vel``. A client without credentials
(or with a wrong password) cannot connect, so it can neither publish nor subscribe; amiro2's
controller, logged in, cannot publish amiro1's ``cmd_vel`` (the hub drops it), and nobody but
the simulator may publish odometry.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh
from tls_certs import make_certificates

from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint, open_session
from auranav.bus.zenoh_security import (
    HubSecurity,
    MemberLogin,
    access_control,
    fleet_publishers,
    is_loopback_endpoint,
)
from auranav.errors import InputError

pytestmark = pytest.mark.timeout(120)

USERS = {"sim": "s-pw", "amiro1_controller": "c1-pw", "amiro2_controller": "c2-pw"}


class Guarded:
    def __init__(self, folder: Path) -> None:
        certs = make_certificates(folder / "tls")
        self.root_ca = certs.root_ca
        credentials = folder / "users.txt"
        credentials.write_text("".join(f"{u}:{p}\n" for u, p in USERS.items()))
        port = free_loopback_endpoint().rsplit(":", 1)[1]
        self.member_hub = f"tls/localhost:{port}"
        publishers = fleet_publishers(
            ["amiro1", "amiro2"],
            {"amiro1": ["amiro1_controller"], "amiro2": ["amiro2_controller"]},
            ["sim"],
        )
        security = HubSecurity(
            certificate=certs.certificate,
            private_key=certs.private_key,
            root_ca=certs.root_ca,
            credentials=credentials,
            publishers=publishers,
        )
        settings = ZenohSettings(hub=f"tls/127.0.0.1:{port}", role="hub", security=security)
        self.hub, role = open_session(settings)
        assert role == "hub"

    def member(self, user: str | None, password: str | None = None) -> zenoh.Session:
        login = None
        if user is not None:
            login = MemberLogin(root_ca=self.root_ca, user=user, password=password or USERS[user])
        session, _ = open_session(ZenohSettings(hub=self.member_hub, login=login))
        return session


@pytest.fixture
def guarded(tmp_path: Path) -> Iterator[Guarded]:
    hub = Guarded(tmp_path)
    try:
        yield hub
    finally:
        hub.hub.close()


def _received(session: zenoh.Session, key: str) -> list[tuple[str, bytes]]:
    got: list[tuple[str, bytes]] = []
    lock = threading.Lock()

    def on_sample(sample: zenoh.Sample) -> None:
        with lock:
            got.append((str(sample.key_expr), sample.payload.to_bytes()))

    session.declare_subscriber(key, on_sample)
    return got


def _wait_for(condition, timeout_s: float = 15.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def test_issue_12_a_client_without_credentials_cannot_publish_or_subscribe(guarded):
    for user, password in [(None, None), ("sim", "wrong"), ("stranger", "x")]:
        with pytest.raises(InputError, match="refused this login"):
            guarded.member(user, password)
    sim = guarded.member("sim")  # and with them, the link works
    sim.close()


def test_issue_12_only_a_robots_controller_publishes_its_cmd_vel(guarded):
    sim = guarded.member("sim")
    got = _received(sim, "*/cmd_vel")
    odom = _received(sim, "*/odom")
    c1, c2 = guarded.member("amiro1_controller"), guarded.member("amiro2_controller")
    try:
        time.sleep(1.0)  # let the declarations reach the hub
        c2.put("amiro1/cmd_vel", b"intruder")  # denied by the hub's access rules
        c2.put("amiro1/odom", b"fake pose")  # denied: only the simulator publishes sensors
        c2.put("amiro2/cmd_vel", b"own")
        c1.put("amiro1/cmd_vel", b"own")
        assert _wait_for(lambda: len(got) >= 2), got
        time.sleep(1.0)  # anything that was let through has arrived by now
        assert sorted(got) == [("amiro1/cmd_vel", b"own"), ("amiro2/cmd_vel", b"own")]
        assert odom == []
        sim.put("amiro1/odom", b"true pose")
        assert _wait_for(lambda: odom == [("amiro1/odom", b"true pose")]), odom
    finally:
        for session in (c1, c2, sim):
            session.close()


def test_rules_and_settings(tmp_path: Path):
    rules = access_control({"a/cmd_vel": ["ctl"], "*/odom": ["sim"]}, ["sim", "ctl", "x"])
    assert rules["default_permission"] == "allow" and len(rules["rules"]) == 2
    assert {tuple(s["usernames"]) for s in rules["subjects"]} == {("sim", "x"), ("ctl", "x")}
    assert is_loopback_endpoint("tcp/127.0.0.1:7477") and is_loopback_endpoint("tls/localhost:1")
    assert not is_loopback_endpoint("tcp/0.0.0.0:7477")
    assert not is_loopback_endpoint("tcp/192.168.1.10:7477")
    with pytest.raises(InputError, match="beyond loopback .* needs zenoh's TLS and auth"):
        ZenohSettings(hub="tcp/0.0.0.0:7477", role="hub")
    ZenohSettings(hub="tcp/0.0.0.0:7477")  # a member may connect anywhere
    with pytest.raises(InputError, match="does not exist"):
        HubSecurity(
            certificate=tmp_path / "none.pem",
            private_key=tmp_path / "none.key",
            root_ca=tmp_path / "ca.pem",
            credentials=tmp_path / "users.txt",
            publishers={},
        )
