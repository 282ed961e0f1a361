"""OrderStore: at-most-once orders that survive a restart (plain sqlite3, no processes)."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from auranav.errors import InputError
from auranav.runtime.order_store import RESTART_REASON, OrderStore, OrderStoreError

pytestmark = pytest.mark.timeout(30)


def test_orders_live_through_reopening_and_never_start_twice(tmp_path: Path) -> None:
    store = OrderStore.in_directory(tmp_path / "data")
    first = store.add("amiro1", "Stock 2", submitted_s=1.0)
    second = store.add("amiro1", "Testing", submitted_s=2.0, time_limit_s=60.0)
    third = store.add("amiro2", "1000", submitted_s=3.0)
    assert [o.order_id for o in store.orders()] == [1, 2, 3]
    assert first.status == "queued" and second.time_limit_s == 60.0
    store.mark_running(1, started_s=4.0)
    with pytest.raises(OrderStoreError, match="order 1 is running, not queued"):
        store.mark_running(1, started_s=5.0)
    store.mark_running(3, started_s=4.5)
    store.finish(3, "succeeded", "", ended_s=9.0)
    with pytest.raises(OrderStoreError, match="already ended"):
        store.finish(3, "failed", "again", ended_s=10.0)
    with pytest.raises(OrderStoreError, match="cancelled, not .running."):
        store.finish(2, "running", "", ended_s=10.0)
    store.set_location("amiro2", 1000)
    store.set_location("amiro2", 2000)
    fourth = store.add("amiro2", "Testing", submitted_s=9.5)
    assert store.finish(fourth.order_id, "cancelled", "cancelled", ended_s=9.6).terminal
    store.close()  # a crash loses nothing committed: reopen

    again = OrderStore.in_directory(tmp_path / "data")
    queued = again.recover(now_s=20.0)
    assert [o.order_id for o in queued] == [second.order_id]
    interrupted = again.get(1)
    assert interrupted.status == "failed" and interrupted.reason == RESTART_REASON
    assert interrupted.started_s == 4.0 and interrupted.ended_s == 20.0
    assert again.get(third.order_id).status == "succeeded"
    assert again.locations() == {"amiro2": 2000}
    assert again.get(fourth.order_id).status == "cancelled"  # ended: untouched by recover
    assert again.add("amiro1", "Assembly 1", submitted_s=21.0).order_id == 5  # never reused
    assert [o.order_id for o in again.orders(robot="amiro1", statuses=["queued"])] == [2, 5]
    with pytest.raises(OrderStoreError, match="unknown order 99; the store holds 5"):
        again.get(99)
    with pytest.raises(OrderStoreError, match="unknown order status"):
        again.orders(statuses=["lost"])


def test_foreign_files_are_refused(tmp_path: Path) -> None:
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"this is not sqlite at all" * 10)
    with pytest.raises(InputError, match="is not an order store"):
        OrderStore(junk)
    other = tmp_path / "other.sqlite"
    db = sqlite3.connect(other)
    db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
    db.execute("INSERT INTO meta VALUES ('schema_version', '7')")
    db.commit()
    db.close()
    with pytest.raises(InputError, match="order store version 7 not supported"):
        OrderStore(other)
