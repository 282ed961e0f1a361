"""SIGTERM and SIGINT ask a command's loop to stop; the previous handlers come back after."""

from __future__ import annotations

import os
import signal

from auranav.runtime.stop_signals import stopped_by_signals


def test_a_signal_calls_stop_and_the_handlers_come_back() -> None:
    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT)}
    calls: list[str] = []
    with stopped_by_signals(lambda: calls.append("stop")):
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGINT)  # no KeyboardInterrupt: the loop ends its own way
    assert calls == ["stop", "stop"]
    assert {s: signal.getsignal(s) for s in before} == before
