import pytest

from auranav.schemas.action_window import ActionWindow, BufferedAction


def act(x, y, t, interrupt=False):
    return BufferedAction(x, y, interrupt, t)


def test_last_action_per_sender_is_summed():
    w = ActionWindow(0.04)
    w.add("a", act(1.0, 0.0, 0.00))
    w.add("a", act(0.5, 0.0, 0.01))  # replaces a's first
    w.add("b", act(0.0, 0.2, 0.02))
    s = w.compose(0.03)
    assert (s.x_mps, s.y_mps) == pytest.approx((0.5, 0.2))
    assert s.senders == ("a", "b")
    assert not s.interrupted_by


def test_actions_older_than_window_drop_out_and_empty_window_is_empty():
    w = ActionWindow(0.04)
    w.add("a", act(1.0, 0.0, 0.00))
    w.add("b", act(0.0, 1.0, 0.03))
    s = w.compose(0.05)
    assert s.senders == ("b",)
    assert (s.x_mps, s.y_mps) == pytest.approx((0.0, 1.0))
    s = w.compose(0.08)
    assert s.empty and (s.x_mps, s.y_mps) == (0.0, 0.0)


def test_older_stamp_does_not_replace_newer():
    w = ActionWindow(0.04)
    w.add("a", act(1.0, 0.0, 0.02))
    w.add("a", act(9.0, 0.0, 0.01))
    assert w.compose(0.02).x_mps == pytest.approx(1.0)


def test_interrupt_stops_and_latches_until_same_sender_sends_common():
    w = ActionWindow(0.04)
    w.add("a", act(1.0, 0.0, 0.00))
    w.add("stay", act(0.0, 0.0, 0.01, interrupt=True))
    s = w.compose(0.02)
    assert s.interrupted_by == ("stay",) and (s.x_mps, s.y_mps) == (0.0, 0.0)
    w.add("a", act(1.0, 0.0, 1.00))
    assert w.compose(1.0).interrupted_by == ("stay",)  # still latched long after the window
    w.add("stay", act(0.1, 0.0, 1.01))
    s = w.compose(1.02)
    assert not s.interrupted_by and s.x_mps == pytest.approx(1.1)
    w.add("stay", act(0.0, 0.0, 1.03, interrupt=True))
    w.clear()
    assert w.compose(1.04).empty


def test_window_must_be_positive():
    with pytest.raises(ValueError, match="positive number of seconds"):
        ActionWindow(0.0)
