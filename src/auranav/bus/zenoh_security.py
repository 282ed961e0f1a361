"""A guarded hub: zenoh's own TLS, user-password authentication and access-control rules.

A hub that listens beyond loopback must be guarded (:class:`HubSecurity`): it listens on a
``tls/HOST:PORT`` endpoint with its certificate and private key, accepts only clients that log
in with a user and password from its credentials file (zenoh's ``usrpwd`` dictionary, one
``user:password`` line each), and zenoh's access control says who may publish what: a key
expression in ``publishers`` may be put only by the users listed for it (every other user of the
credentials file is denied ``put`` on it at the hub). A client without credentials, or with
wrong ones, cannot open a link at all, so it can neither publish nor subscribe.

A member logs in with :class:`MemberLogin` (the CA certificate that signed the hub's, a user and
a password), typically from ``$AURANAV_ZENOH_USER``, ``$AURANAV_ZENOH_PASSWORD`` and
``$AURANAV_ZENOH_ROOT_CA``. Private keys and passwords live in files the operator makes; none is
shipped with auranav.

The default rules of a fleet (:func:`fleet_publishers`): only a robot's controllers publish its
``cmd_vel``, only the simulator (or a robot's driver) its sensor topics.
"""

from __future__ import annotations

import ipaddress
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import zenoh

from auranav.errors import InputError
from auranav.validation import Text, config_model

SENSOR_TOPICS: tuple[str, ...] = (
    "odom",
    "pose",
    "proximity_ring/values",
    "proximity_floor/values",
    "rfid_tag_list",
)
"""Topics of a robot's hardware (the simulator or the robot's driver publishes them)."""


@config_model
class MemberLogin:
    """How a component logs in to a guarded hub.

    Parameters
    ----------
    root_ca : Path
        The CA certificate (PEM) that signed the hub's certificate.
    user, password : str
        Its credentials (a line of the hub's credentials file).
    """

    root_ca: Path
    user: Text
    password: Text


@config_model
class HubSecurity:
    """TLS, authentication and access control of a hub.

    Parameters
    ----------
    certificate, private_key : Path
        The hub's TLS certificate and its private key (PEM).
    root_ca : Path
        The CA certificate (PEM) clients and other hubs verify against.
    credentials : Path
        ``user:password`` lines: every user that may connect.
    publishers : dict of str to tuple of str
        Key expression (``amiro1/cmd_vel``, ``*/odom``) -> the users that alone may put on it.
    login : MemberLogin or None
        The hub's own login to the hubs it connects to (other machines).
    """

    certificate: Path
    private_key: Path
    root_ca: Path
    credentials: Path
    publishers: dict[Text, tuple[Text, ...]]
    login: MemberLogin | None = None

    def __post_init__(self) -> None:
        for name in ("certificate", "private_key", "root_ca", "credentials"):
            path = getattr(self, name)
            if not path.is_file():
                raise InputError(f"security: {name} {path} does not exist")
        users = self.users()
        for key, owners in self.publishers.items():
            unknown = [u for u in owners if u not in users]
            if unknown:
                raise InputError(
                    f"security: publishers of {key!r} name users {unknown} that are not in "
                    f"{self.credentials}"
                )

    def users(self) -> list[str]:
        """Return the user names of the credentials file, in file order."""
        return list(read_credentials(self.credentials))


def read_credentials(path: Path) -> dict[str, str]:
    """Read a credentials file: ``user:password`` per line (blank lines and ``#`` skipped).

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    dict of str to str
        User -> password.

    Raises
    ------
    InputError
        Unreadable, or a line without ``:``.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read credentials file {path}: {error}") from None
    out: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        user, sep, password = line.partition(":")
        if not sep or not user or not password:
            raise InputError(f"{path}: line {number} must be user:password")
        out[user] = password
    return out


def fleet_publishers(
    robots: Iterable[str], controllers: Mapping[str, Sequence[str]], simulator: Sequence[str]
) -> dict[str, tuple[str, ...]]:
    """Return the default publishing rights of a fleet.

    Parameters
    ----------
    robots : iterable of str
        Robot names.
    controllers : mapping of str to sequence of str
        Robot -> the users of its controller processes (they alone publish its ``cmd_vel``).
    simulator : sequence of str
        The users that publish every robot's sensor topics (the simulator, or drivers).

    Returns
    -------
    dict of str to tuple of str
        Key expression -> users, for :attr:`HubSecurity.publishers`.
    """
    out: dict[str, tuple[str, ...]] = {}
    for robot in robots:
        out[f"{robot}/cmd_vel"] = tuple(controllers.get(robot, ()))
    for topic in SENSOR_TOPICS:
        out[f"*/{topic}"] = tuple(simulator)
    return out


def access_control(publishers: Mapping[str, Sequence[str]], users: Sequence[str]) -> dict[str, Any]:
    """Return zenoh's ``access_control`` section for ``publishers`` (see the module docstring).

    Parameters
    ----------
    publishers : mapping of str to sequence of str
        Key expression -> the users that alone may put on it.
    users : sequence of str
        Every user that can connect.

    Returns
    -------
    dict
        ``{enabled, default_permission: allow, rules, subjects, policies}``: one deny rule
        (``put`` and ``delete``, ingress) per guarded key expression, applied to every other
        user.
    """
    rules: list[dict[str, Any]] = []
    subjects: list[dict[str, Any]] = []
    policies: list[dict[str, Any]] = []
    for index, (key, owners) in enumerate(sorted(publishers.items())):
        others = [u for u in users if u not in owners]
        if not others:
            continue
        rule, subject = f"guard{index}", f"not_owners{index}"
        rules.append(
            {
                "id": rule,
                "permission": "deny",
                "flows": ["ingress"],
                "messages": ["put", "delete"],
                "key_exprs": [key],
            }
        )
        subjects.append({"id": subject, "usernames": others})
        policies.append({"rules": [rule], "subjects": [subject]})
    return {
        "enabled": True,
        "default_permission": "allow",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    }


def is_loopback_endpoint(endpoint: str) -> bool:
    """Return whether a zenoh endpoint (``tcp/127.0.0.1:7477``) listens on loopback only.

    Parameters
    ----------
    endpoint : str
        A zenoh locator.

    Returns
    -------
    bool
        True for 127.0.0.0/8, ::1 and ``localhost``; False for any other address (0.0.0.0, a
        LAN address, a host name).
    """
    _, _, address = endpoint.partition("/")
    host = address.rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def apply_hub_security(config: zenoh.Config, security: HubSecurity) -> None:
    """Add TLS listening, the credentials dictionary and the access rules to a hub's config.

    Parameters
    ----------
    config : zenoh.Config
        The hub's configuration (modified).
    security : HubSecurity
        The guard.
    """
    tls = {
        "listen_certificate": str(security.certificate),
        "listen_private_key": str(security.private_key),
        "root_ca_certificate": str(security.root_ca),
    }
    config.insert_json5("transport/link/tls", json.dumps(tls))
    auth: dict[str, str] = {"dictionary_file": str(security.credentials)}
    if security.login is not None:
        auth.update(user=security.login.user, password=security.login.password)
    config.insert_json5("transport/auth/usrpwd", json.dumps(auth))
    rules = access_control(security.publishers, security.users())
    config.insert_json5("access_control", json.dumps(rules))


def apply_member_login(config: zenoh.Config, login: MemberLogin) -> None:
    """Add the CA certificate and the user-password login to a member's config.

    Parameters
    ----------
    config : zenoh.Config
        The member's configuration (modified).
    login : MemberLogin
        Its login.
    """
    config.insert_json5(
        "transport/link/tls", json.dumps({"root_ca_certificate": str(login.root_ca)})
    )
    config.insert_json5(
        "transport/auth/usrpwd", json.dumps({"user": login.user, "password": login.password})
    )
