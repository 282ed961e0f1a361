"""Every message type that crosses a process boundary in the runtime, in one registry."""

from __future__ import annotations

from auranav.bus.registry import MessageRegistry, bus_registry
from auranav.planning.messages import PLANNING_MESSAGE_TYPES
from auranav.runtime.remote_sequencer import REMOTE_SEQUENCER_TYPES
from auranav.schemas.messages import SCHEMA_MESSAGE_TYPES
from auranav.services.beacon_messages import BEACON_MESSAGE_TYPES
from auranav.services.field_server import FIELD_MESSAGE_TYPES


def runtime_registry() -> MessageRegistry:
    """Return the registry of the bus, schema, service, planning and plan-action messages.

    Returns
    -------
    MessageRegistry
        Every type a component of the runtime may publish.
    """
    return bus_registry().extended(
        *SCHEMA_MESSAGE_TYPES,
        *BEACON_MESSAGE_TYPES,
        *FIELD_MESSAGE_TYPES,
        *PLANNING_MESSAGE_TYPES,
        *REMOTE_SEQUENCER_TYPES,
    )
