"""How an auranav process joins the zenoh network: loopback by default, several machines by choice.

Topology: one *hub* per machine, a zenoh router that listens on the hub endpoint (default
``tcp/127.0.0.1:7477``), and every component a zenoh *client* of its machine's hub. ``auranav
launch`` is the hub of the fleet it starts (``auranav node hub`` runs one alone). Clients of
a router never lose a first message (the router knows every subscriber before a client may
publish), which plain zenoh peers, linking to each other through gossip, did in 14-17 of 40
start-ups in our trials. A component killed outright closes its link and its liveliness
tokens vanish at once; one that hangs or loses the network is noticed within the link lease
(:data:`DEFAULT_LEASE_S`, shortened from zenoh's 10 s). A client whose hub restarts
reconnects by itself.

Default (no configuration file): multicast scouting off and every endpoint on ``127.0.0.1``,
so nothing leaves the machine. Several machines: each machine's hub listens on its LAN address
and connects to the other hubs (``ZenohSettings(hub="tcp/0.0.0.0:7477", role="hub",
connect=("tcp/192.168.1.10:7477",))``, or ``auranav node hub --listen ... --connect ...``),
components keep connecting to their local hub. A zenoh JSON5 file (``--zenoh-config FILE``
or ``$AURANAV_ZENOH_CONFIG``) replaces all of this: it is read with ``zenoh.Config.from_file``
and nothing is overridden (README, section "Distributed runtime").
"""

from __future__ import annotations

import json
import os
import socket
from collections.abc import Mapping
from dataclasses import field, replace
from pathlib import Path
from typing import Literal

import zenoh

from auranav.bus.zenoh_security import (
    HubSecurity,
    MemberLogin,
    apply_hub_security,
    apply_member_login,
    is_loopback_endpoint,
)
from auranav.errors import InputError
from auranav.validation import Number, Text, config_model

DEFAULT_HUB_ENDPOINT = "tcp/127.0.0.1:7477"
"""The rendezvous endpoint of a single-machine fleet."""
DEFAULT_LEASE_S = 2.0
"""Lease of a zenoh link in seconds: a silent peer counts as gone after this long."""
ENV_CONFIG = "AURANAV_ZENOH_CONFIG"
"""Environment variable naming a zenoh JSON5 configuration file."""
ENV_HUB = "AURANAV_ZENOH_HUB"
"""Environment variable overriding the hub endpoint."""
ENV_USER = "AURANAV_ZENOH_USER"
"""Environment variable: the user a member logs in to a guarded hub with."""
ENV_PASSWORD = "AURANAV_ZENOH_PASSWORD"
"""Environment variable: that user's password."""
ENV_ROOT_CA = "AURANAV_ZENOH_ROOT_CA"
"""Environment variable: the CA certificate (PEM) of the guarded hub's certificate."""

Role = Literal["hub", "member"]
"""``hub``: a zenoh router listening on the hub endpoint; ``member``: a client of it."""


@config_model
class ZenohSettings:
    """Where a process listens and whom it connects to.

    Parameters
    ----------
    hub : str
        The rendezvous endpoint (a zenoh locator such as ``tcp/127.0.0.1:7477``).
    role : {"hub", "member"}
        ``hub`` listens on ``hub`` as a zenoh router; ``member`` connects to it as a client.
    connect : tuple of str
        Further endpoints: for a hub, the hubs of other machines; for a member, fallback hubs.
    config_file : Path or None
        A zenoh JSON5 configuration file; when set, it alone configures the session.
    lease_s : float
        Link lease in seconds (loopback mode only).
    security : HubSecurity or None
        A hub's TLS, credentials and access rules; required for a hub that listens beyond
        loopback (:mod:`auranav.bus.zenoh_security`).
    login : MemberLogin or None
        A member's login to a guarded hub.
    """

    hub: Text = DEFAULT_HUB_ENDPOINT
    role: Role = "member"
    connect: tuple[Text, ...] = field(default=())
    config_file: Path | None = None
    lease_s: Number = DEFAULT_LEASE_S
    security: HubSecurity | None = None
    login: MemberLogin | None = None

    def __post_init__(self) -> None:
        for endpoint in (self.hub, *self.connect):
            _check_endpoint(endpoint)
        if not 0.1 <= self.lease_s <= 60.0:
            raise InputError(f"zenoh lease_s must be in [0.1, 60] s, got {self.lease_s!r}")
        if self.role == "hub" and self.config_file is None:
            if self.security is None and not is_loopback_endpoint(self.hub):
                raise InputError(
                    f"a hub listening beyond loopback ({self.hub}) needs zenoh's TLS and "
                    "authentication: give its machine profile a 'security' section "
                    "(README, 'A guarded hub')"
                )
            if self.security is not None and not self.hub.startswith("tls/"):
                raise InputError(
                    f"a guarded hub listens on a tls/HOST:PORT endpoint, got {self.hub!r}"
                )

    @classmethod
    def from_env(
        cls, environ: Mapping[str, str] | None = None, *, role: Role = "member"
    ) -> ZenohSettings:
        """Return settings from ``$AURANAV_ZENOH_CONFIG`` and ``$AURANAV_ZENOH_HUB``.

        Parameters
        ----------
        environ : mapping or None
            The environment (default ``os.environ``).
        role : {"hub", "member"}
            The role to take.

        Returns
        -------
        ZenohSettings
            The settings (defaults where a variable is unset or empty).
        """
        env = os.environ if environ is None else environ
        config = env.get(ENV_CONFIG) or None
        hub = env.get(ENV_HUB) or DEFAULT_HUB_ENDPOINT
        login = None
        if env.get(ENV_USER):
            login = MemberLogin(
                root_ca=Path(env.get(ENV_ROOT_CA, "")),
                user=env[ENV_USER],
                password=env.get(ENV_PASSWORD, ""),
            )
        return cls(
            hub=hub, role=role, config_file=None if config is None else Path(config), login=login
        )

    def with_role(self, role: Role) -> ZenohSettings:
        """Return a copy with another role.

        Parameters
        ----------
        role : {"hub", "member"}
            The new role.

        Returns
        -------
        ZenohSettings
            The copy.
        """
        return replace(self, role=role)


def _check_endpoint(endpoint: str) -> None:
    proto, sep, address = endpoint.partition("/")
    if not sep or proto not in ("tcp", "udp", "tls", "quic", "unixsock-stream") or not address:
        raise InputError(f"zenoh endpoint must look like tcp/HOST:PORT, got {endpoint!r}")


def loopback_config(
    *,
    listen: list[str],
    connect: list[str],
    mode: str = "peer",
    lease_s: float = DEFAULT_LEASE_S,
) -> zenoh.Config:
    """Return a zenoh configuration: no multicast scouting, the given mode and endpoints.

    Parameters
    ----------
    listen : list of str
        Listen endpoints.
    connect : list of str
        Connect endpoints.
    mode : {"router", "peer", "client"}
        The zenoh mode.
    lease_s : float
        Link lease in seconds.

    Returns
    -------
    zenoh.Config
        The configuration.
    """
    config = zenoh.Config()
    config.insert_json5("mode", json.dumps(mode))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("listen/endpoints", json.dumps(listen))
    config.insert_json5("connect/endpoints", json.dumps(connect))
    config.insert_json5("transport/link/tx/lease", str(round(lease_s * 1000)))
    config.insert_json5("transport/link/tx/keep_alive", "4")
    return config


def open_session(settings: ZenohSettings) -> tuple[zenoh.Session, str]:
    """Open a zenoh session as ``settings`` say.

    Parameters
    ----------
    settings : ZenohSettings
        Where to listen and connect.

    Returns
    -------
    session : zenoh.Session
        The open session (close it when done).
    role : str
        ``"file"`` (configured by a file), ``"hub"`` or ``"member"``.

    Raises
    ------
    InputError
        If the configuration file cannot be read, a hub cannot listen on its endpoint (taken),
        or a member finds no hub.
    """
    if settings.config_file is not None:
        path = settings.config_file
        if not path.is_file():
            raise InputError(f"zenoh configuration file {path} does not exist")
        try:
            config = zenoh.Config.from_file(str(path))
        except zenoh.ZError as exc:
            raise InputError(f"zenoh configuration file {path} is invalid: {exc}") from None
        return _open(config, f"a zenoh session from {path}"), "file"
    if settings.role == "hub":
        config = loopback_config(
            listen=[settings.hub],
            connect=list(settings.connect),
            mode="router",
            lease_s=settings.lease_s,
        )
        if settings.security is not None:
            apply_hub_security(config, settings.security)
        return _open(config, f"the zenoh hub on {settings.hub}"), "hub"
    config = loopback_config(
        listen=[],
        connect=[settings.hub, *settings.connect],
        mode="client",
        lease_s=settings.lease_s,
    )
    if settings.login is not None:
        apply_member_login(config, settings.login)
    try:
        return zenoh.open(config), "member"
    except zenoh.ZError:
        guarded = settings.login is not None or settings.hub.startswith("tls/")
        refused = (
            " or it refused this login (check $AURANAV_ZENOH_USER, $AURANAV_ZENOH_PASSWORD, "
            "$AURANAV_ZENOH_ROOT_CA)"
            if guarded
            else ""
        )
        raise InputError(
            f"no auranav hub at {settings.hub}{refused}: start one with 'auranav launch FILE' "
            "or 'auranav node hub' (or pass --hub / set $AURANAV_ZENOH_HUB)"
        ) from None


def _open(config: zenoh.Config, what: str) -> zenoh.Session:
    try:
        return zenoh.open(config)
    except zenoh.ZError as exc:
        raise InputError(f"cannot open {what}: {exc}") from None


def free_loopback_endpoint() -> str:
    """Return ``tcp/127.0.0.1:<port>`` with a port that is free right now (for tests, launches).

    Returns
    -------
    str
        A zenoh endpoint on loopback.
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    return f"tcp/127.0.0.1:{port}"
