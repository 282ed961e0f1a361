"""Services: request/reply over topics, with errors and timeouts on the bus's clock.

Wire layout (only messages, no shared Python objects, so the server may sit in another
process): the client publishes a :class:`~auranav.bus.messages.ServiceRequest` (request id, its
own reply topic, the request) on ``<service>/request``; the server answers with a
:class:`~auranav.bus.messages.ServiceReply` (the reply, or the handler's error text) on that reply
topic. Sketch::

    bus.serve("/beacon/classify", TagQuery, TagInfo, handler)          # server side
    beacon = bus.service_client("/beacon/classify", TagQuery, TagInfo)  # client side
    future = beacon.call(TagQuery(1002), timeout_s=0.5)
    executor.run_until_done(future.done, timeout_s=1.0)
    info = future.result()       # TagInfo, or raises ServiceError / ServiceTimeout

A call never hangs: its future resolves with the reply, with :class:`ServiceError` (the handler
raised, or answered with the wrong type) or with :class:`ServiceTimeout` once ``timeout_s``
seconds of the bus's clock pass without a reply (no server, or a server too slow). A late reply
is ignored. Should two servers answer, the first reply counts.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Generic, TypeVar

from auranav.bus.endpoint import Cancellable, Endpoint, Sender
from auranav.bus.errors import ServiceError, ServiceTimeout, TopicNameError, TopicTypeError
from auranav.bus.future import Future
from auranav.bus.messages import Message, ServiceReply, ServiceRequest
from auranav.bus.topics import service_reply, service_request, validate_topic

Req = TypeVar("Req", bound=Message)
Rep = TypeVar("Rep", bound=Message)

_log = logging.getLogger(__name__)


class ServiceServer(Generic[Req, Rep]):
    """Answers the calls of one service (made by :meth:`Bus.serve`).

    Parameters
    ----------
    bus : Endpoint
        The bus.
    name : str
        The service name.
    request_type, reply_type : type
        Message types of request and reply.
    handler : callable
        ``handler(request) -> reply``; an exception it raises becomes the caller's
        ``ServiceError`` (type and text of the exception).
    """

    def __init__(
        self,
        bus: Endpoint,
        name: str,
        request_type: type[Req],
        reply_type: type[Rep],
        handler: Callable[[Req], Rep],
    ) -> None:
        self.name = validate_topic(name)
        self.request_type = request_type
        self.reply_type = reply_type
        self._bus = bus
        self._handler = handler
        self._reply_publishers: dict[str, Sender[ServiceReply]] = {}
        self.calls = 0
        """Requests answered so far."""
        self._subscription = bus.subscribe(service_request(name), ServiceRequest, self._on_request)

    def _on_request(self, envelope: ServiceRequest) -> None:
        try:
            validate_topic(envelope.reply_topic)
        except TopicNameError as exc:
            _log.warning("service %s: dropped request %s: %s", self.name, envelope.request_id, exc)
            return
        payload: Message | None = None
        error: str | None = None
        request = envelope.payload
        if not isinstance(request, self.request_type):
            error = (
                f"service {self.name} takes {self.request_type.__name__}, "
                f"got {type(request).__name__}"
            )
        else:
            try:
                reply = self._handler(request)
            except Exception as exc:  # the error travels to the caller
                error = f"{type(exc).__name__}: {exc}"
                _log.info(
                    "service %s: handler failed on %s: %s", self.name, envelope.request_id, error
                )
            else:
                if isinstance(reply, self.reply_type):
                    payload = reply
                else:
                    error = (
                        f"handler of {self.name} returned {type(reply).__name__}, "
                        f"expected {self.reply_type.__name__}"
                    )
        self.calls += 1
        publisher = self._reply_publishers.get(envelope.reply_topic)
        if publisher is None:
            publisher = self._bus.publisher(envelope.reply_topic, ServiceReply)
            self._reply_publishers[envelope.reply_topic] = publisher
        publisher.publish(
            ServiceReply(envelope.request_id, payload, error, self._bus.clock.now_s())
        )

    def close(self) -> None:
        """Stop answering."""
        self._bus.unsubscribe(self._subscription)


class ServiceClient(Generic[Req, Rep]):
    """Calls one service (made by :meth:`Bus.service_client`).

    Parameters
    ----------
    bus : Endpoint
        The bus.
    name : str
        The service name.
    request_type, reply_type : type
        Message types of request and reply.
    """

    def __init__(
        self, bus: Endpoint, name: str, request_type: type[Req], reply_type: type[Rep]
    ) -> None:
        self.name = validate_topic(name)
        self.request_type = request_type
        self.reply_type = reply_type
        self._bus = bus
        self._pending: dict[str, tuple[Future[Rep], Cancellable]] = {}
        self.reply_topic = service_reply(name, bus.node, bus.new_serial())
        self._requests = bus.publisher(service_request(name), ServiceRequest)
        self._subscription = bus.subscribe(self.reply_topic, ServiceReply, self._on_reply)

    def call(self, request: Req, timeout_s: float) -> Future[Rep]:
        """Send ``request``; the returned future resolves with the reply or an error.

        Parameters
        ----------
        request : Message
            A message of the request type.
        timeout_s : float
            Seconds of the bus's clock to wait for the reply, > 0.

        Returns
        -------
        Future
            Resolves (during message delivery) with the reply, :class:`ServiceError` or
            :class:`ServiceTimeout`.

        Raises
        ------
        TopicTypeError
            If ``request`` is not of the request type.
        """
        if not isinstance(request, self.request_type):
            raise TopicTypeError(self.name, self.request_type.__name__, type(request).__name__)
        if not (timeout_s > 0 and math.isfinite(timeout_s)):
            raise ValueError(f"timeout_s must be finite and > 0, got {timeout_s!r}")
        request_id = self._bus.new_id()
        future: Future[Rep] = Future(f"call {request_id} of {self.name}")
        timer = self._bus.call_later(timeout_s, lambda: self._expire(request_id, timeout_s))
        self._pending[request_id] = (future, timer)
        self._requests.publish(
            ServiceRequest(request_id, self.reply_topic, request, self._bus.clock.now_s())
        )
        return future

    @property
    def pending(self) -> int:
        """Calls still waiting for their reply."""
        return len(self._pending)

    def _on_reply(self, reply: ServiceReply) -> None:
        entry = self._pending.pop(reply.request_id, None)
        if entry is None:
            _log.debug(
                "service %s: ignored late or duplicate reply %s", self.name, reply.request_id
            )
            return
        future, timer = entry
        timer.cancel()
        if reply.error is not None:
            future.set_exception(ServiceError(self.name, reply.error))
        elif not isinstance(reply.payload, self.reply_type):
            got = type(reply.payload).__name__
            future.set_exception(
                ServiceError(self.name, f"reply is {got}, expected {self.reply_type.__name__}")
            )
        else:
            future.set_result(reply.payload)

    def _expire(self, request_id: str, timeout_s: float) -> None:
        entry = self._pending.pop(request_id, None)
        if entry is not None:
            entry[0].set_exception(ServiceTimeout(self.name, timeout_s))

    def close(self) -> None:
        """Stop listening for replies; pending calls fail now with a ``ServiceError``."""
        self._bus.unsubscribe(self._subscription)
        for request_id in list(self._pending):
            future, timer = self._pending.pop(request_id)
            timer.cancel()
            future.set_exception(ServiceError(self.name, "client closed before the reply"))
