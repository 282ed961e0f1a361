"""The wire frame of a message on zenoh: a 3-byte header and the codec's compact JSON.

Layout of one zenoh payload::

    b"AN"  frame version (1 byte, now 1)  UTF-8 JSON of Codec.encode(message)

The JSON part carries the message's type name and schema version (``{"type", "version",
"fields"}``, see :mod:`auranav.bus.codec`), and decoding checks every field against the
registered type, so a frame is both versioned (frame and message schema) and schema-checked.
JSON was chosen over a hand-written binary packer: the C ``json`` module encodes and decodes a
sensor message in a few microseconds, faster than any pure-Python ``struct`` packing of the same
dict, and a typical message is 100-250 bytes, far below zenoh's batch size. ``pickle`` is never
used: a payload from the network can only ever become a registered message type.

The sender's name travels in the zenoh attachment (UTF-8), so a frame that fails to decode can
be logged with topic *and* sender.
"""

from __future__ import annotations

from auranav.bus.codec import Codec
from auranav.bus.errors import DecodeError
from auranav.bus.messages import Message

FRAME_MAGIC = b"AN"
"""The first two bytes of every auranav frame."""
FRAME_VERSION = 1
"""Version of the frame layout (not of a message schema, which the JSON part carries)."""
MAX_FRAME_BYTES = 1 << 20
"""Largest frame accepted (1 MiB); bus messages are plain data of a few hundred bytes."""

_HEADER = FRAME_MAGIC + bytes([FRAME_VERSION])


def encode_frame(codec: Codec, message: Message) -> bytes:
    """Return the zenoh payload of ``message``.

    Parameters
    ----------
    codec : Codec
        The codec of the message registry.
    message : Message
        A message of a registered type.

    Returns
    -------
    bytes
        Header plus compact JSON.

    Raises
    ------
    EncodeError
        If the message cannot be encoded (unregistered type, non-finite float ...).
    """
    return _HEADER + codec.dumps(message).encode("utf-8")


def decode_frame(codec: Codec, payload: bytes) -> Message:
    """Return the message of a zenoh payload made by :func:`encode_frame`.

    Parameters
    ----------
    codec : Codec
        The codec of the message registry.
    payload : bytes
        The received bytes.

    Returns
    -------
    Message
        The decoded message.

    Raises
    ------
    DecodeError
        If the payload is too large, lacks the header, has another frame version, or its JSON
        does not match a registered message type.
    """
    if len(payload) > MAX_FRAME_BYTES:
        raise DecodeError("", "", f"frame of {len(payload)} bytes exceeds {MAX_FRAME_BYTES}")
    if len(payload) < len(_HEADER) or payload[:2] != FRAME_MAGIC:
        raise DecodeError("", "", f"not an auranav frame (starts with {payload[:8]!r})")
    if payload[2] != FRAME_VERSION:
        raise DecodeError(
            "", "", f"frame version {payload[2]} not supported (this side has {FRAME_VERSION})"
        )
    return codec.loads(payload[3:])
