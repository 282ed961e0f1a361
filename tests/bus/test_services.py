from __future__ import annotations

import pytest
from bus_testing import AddReply, AddRequest, TwoNodes

from auranav.bus.errors import NotDoneError, ServiceError, ServiceTimeout, TopicTypeError
from auranav.bus.messages import Empty

SERVICE = "/calc/add"


def _add(request: AddRequest) -> AddReply:
    if request.a < 0:
        raise ValueError(f"a must be >= 0, got {request.a}")
    return AddReply(request.a + request.b)


def test_reply_across_buses(nodes: TwoNodes) -> None:
    server = nodes.server.serve(SERVICE, AddRequest, AddReply, _add)
    client = nodes.client.service_client(SERVICE, AddRequest, AddReply)
    first = client.call(AddRequest(2, 3), timeout_s=0.5)
    second = client.call(AddRequest(10, 1), timeout_s=0.5)
    assert not first.done()
    with pytest.raises(NotDoneError, match="has not completed yet"):
        first.result()
    nodes.executor.run_until_done(second.done, timeout_s=1.0)
    assert first.result() == AddReply(5)
    assert second.result() == AddReply(11)
    assert nodes.clock.now_s() == 0.0  # answered at the instant of the call
    assert server.calls == 2
    assert client.pending == 0
    # the timeout timers were withdrawn: nothing fires later
    assert nodes.executor.next_event_ns() is None


def test_handler_error_becomes_service_error(nodes: TwoNodes) -> None:
    nodes.server.serve(SERVICE, AddRequest, AddReply, _add)
    client = nodes.client.service_client(SERVICE, AddRequest, AddReply)
    future = client.call(AddRequest(-1, 3), timeout_s=0.5)
    nodes.executor.run_until_done(future.done, timeout_s=1.0)
    error = future.exception()
    assert isinstance(error, ServiceError) and not isinstance(error, ServiceTimeout)
    assert error.service == SERVICE
    with pytest.raises(
        ServiceError, match=r"service /calc/add failed: ValueError: a must be >= 0, got -1"
    ):
        future.result()


def test_wrong_reply_type_from_handler(nodes: TwoNodes) -> None:
    nodes.server.serve(SERVICE, AddRequest, AddReply, lambda r: Empty())  # type: ignore[arg-type,return-value]
    future = nodes.client.service_client(SERVICE, AddRequest, AddReply).call(
        AddRequest(1, 1), timeout_s=0.5
    )
    nodes.executor.run_until_done(future.done, timeout_s=1.0)
    with pytest.raises(ServiceError, match="returned Empty, expected AddReply"):
        future.result()


def test_no_server_times_out_on_the_simulated_clock(nodes: TwoNodes) -> None:
    client = nodes.client.service_client(SERVICE, AddRequest, AddReply)
    future = client.call(AddRequest(1, 2), timeout_s=0.25)
    assert nodes.executor.run_until_done(future.done, timeout_s=10.0)
    assert nodes.clock.now_ns() == 250_000_000  # exactly at the timeout, not later
    with pytest.raises(ServiceTimeout, match=r"service /calc/add gave no reply within 0.25 s"):
        future.result()
    assert client.pending == 0


def test_late_reply_is_ignored(nodes: TwoNodes) -> None:
    client = nodes.client.service_client(SERVICE, AddRequest, AddReply)
    future = client.call(AddRequest(1, 2), timeout_s=0.1)
    nodes.executor.run_until(0.2)
    assert isinstance(future.exception(), ServiceTimeout)
    nodes.server.serve(SERVICE, AddRequest, AddReply, _add)
    again = client.call(AddRequest(4, 4), timeout_s=0.1)
    nodes.executor.run_until(0.3)
    assert again.result() == AddReply(8)


def test_request_of_wrong_type_is_refused_at_the_client(nodes: TwoNodes) -> None:
    client = nodes.client.service_client(SERVICE, AddRequest, AddReply)
    with pytest.raises(TopicTypeError, match="topic /calc/add carries AddRequest, got Empty"):
        client.call(Empty(), timeout_s=0.1)  # type: ignore[arg-type]


def test_server_refuses_a_request_of_another_type(nodes: TwoNodes) -> None:
    nodes.server.serve(SERVICE, AddRequest, AddReply, _add)
    future = nodes.client.service_client(SERVICE, Empty, AddReply).call(Empty(), timeout_s=0.5)
    nodes.executor.run_until_done(future.done, timeout_s=1.0)
    with pytest.raises(ServiceError, match="takes AddRequest, got Empty"):
        future.result()


def test_done_callback_runs_on_resolution(nodes: TwoNodes) -> None:
    nodes.server.serve(SERVICE, AddRequest, AddReply, _add)
    seen: list[int] = []
    future = nodes.client.service_client(SERVICE, AddRequest, AddReply).call(
        AddRequest(1, 1), timeout_s=0.5
    )
    future.add_done_callback(lambda f: seen.append(f.result().total))
    nodes.executor.run_until(0.01)
    assert seen == [2]


def test_timeout_on_a_wall_clock_does_not_hang() -> None:
    from auranav.bus.bus import Bus
    from auranav.bus.clock import WallClock
    from auranav.bus.executor import Executor

    bus = Bus(clock=WallClock(speed=50.0))  # 0.5 clock seconds pass in 10 ms
    future = bus.service_client(SERVICE, AddRequest, AddReply).call(AddRequest(1, 1), timeout_s=0.5)
    assert Executor(bus).run_until_done(future.done, timeout_s=5.0)
    assert isinstance(future.exception(), ServiceTimeout)
    assert 0.5 <= bus.clock.now_s() < 5.0
