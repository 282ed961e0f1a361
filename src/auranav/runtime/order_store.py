"""Orders that survive a restart of the mission planner: a small SQLite store (stdlib sqlite3).

Semantics (exactly once): every order gets a store id when submitted and is written before the
submitter hears of it; QUEUED -> RUNNING is a compare-and-set (:meth:`OrderStore.mark_running`
refuses an order that is not queued), and every change is committed at once, so a ``kill -9``
loses nothing acknowledged. A running order's *step* (:class:`OrderStep`: the state of its
plan, the leg driven and the last waypoint passed) is kept as the plan goes on. After a restart
the orders left RUNNING (:meth:`OrderStore.interrupted`, with their steps) are resumed from where
their robots stand, never started again from the beginning, and the QUEUED ones are handed back,
oldest first, to be started as before; :meth:`OrderStore.recover` instead fails the RUNNING
ones (for a planner that cannot resume). Finished orders are never touched again. Each robot's
last known tag is kept too.

Usage::

    store = OrderStore.in_directory(Path("data"))
    order = store.add("amiro1", "Stock 2", submitted_s=clock.now_s())
    store.mark_running(order.order_id, started_s=...)
    store.finish(order.order_id, "succeeded", "", ended_s=...)
    store.set_location("amiro1", 2000)
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from auranav.errors import AuranavError, InputError

SCHEMA_VERSION = 1
"""Version of the table layout (a store of another version is refused, never rewritten)."""
STORE_FILE = "orders.sqlite"
"""File name of the store inside its data directory."""
STATUSES = ("queued", "running", "succeeded", "failed", "cancelled")
"""The statuses an order can have (the values of ``planning.OrderStatus``)."""
TERMINAL_STATUSES = ("succeeded", "failed", "cancelled")
"""The statuses of an order that has ended (never changed again)."""
RESTART_REASON = "interrupted by a restart of the mission planner (not run again)"
"""Failure reason of orders that were running when the planner stopped."""


class OrderStoreError(AuranavError):
    """The store refuses a change (unknown order, or a transition that is not allowed)."""


@dataclass(frozen=True)
class StoredOrder:
    """One order as stored.

    Parameters
    ----------
    order_id : int
        Store id, 1, 2, ... (never reused).
    robot : str
        Robot name.
    station : str
        Station as the client gave it (name or tag id).
    status : str
        One of :data:`STATUSES`.
    reason : str
        Why it failed ("" otherwise).
    submitted_s, started_s, ended_s : float
        Clock times in seconds (-1 when not yet).
    time_limit_s : float
        Longest run the client asked for (0: the planner's default).
    """

    order_id: int
    robot: str
    station: str
    status: str
    reason: str
    submitted_s: float
    started_s: float
    ended_s: float
    time_limit_s: float = 0.0

    @property
    def terminal(self) -> bool:
        """Whether the order has ended."""
        return self.status in TERMINAL_STATUSES


@dataclass(frozen=True)
class OrderStep:
    """Where a running order's plan stood when last stored.

    Parameters
    ----------
    order_id : int
        Store id.
    state : str
        State of the plan machine (``navigate_to_gateway``, ...).
    leg_index, leg_count : int
        The leg driven and the plan's number of legs.
    last_tag : int
        Last waypoint passed (-1: none yet).
    updated_s : float
        Clock time of the record, seconds.
    """

    order_id: int
    state: str
    leg_index: int
    leg_count: int
    last_tag: int
    updated_s: float


_COLUMNS = "order_id, robot, station, status, reason, submitted_s, started_s, ended_s, time_limit_s"


class OrderStore:
    """The persistent orders of one mission planner.

    Parameters
    ----------
    path : Path
        The SQLite file (created with its directory if missing).

    Raises
    ------
    InputError
        If the file is not an order store of this version.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._db = sqlite3.connect(self.path, isolation_level=None, timeout=5.0)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=FULL")
            self._create()
        except sqlite3.DatabaseError as exc:
            raise InputError(f"{self.path} is not an order store: {exc}") from None

    @classmethod
    def in_directory(cls, data_dir: Path) -> OrderStore:
        """Open (or create) the store ``data_dir/orders.sqlite``.

        Parameters
        ----------
        data_dir : Path
            The data directory.

        Returns
        -------
        OrderStore
            The store.
        """
        return cls(Path(data_dir) / STORE_FILE)

    def _create(self) -> None:
        db = self._db
        db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        row = db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        if row is None:
            db.execute("BEGIN IMMEDIATE")
            db.execute("INSERT INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            db.execute(
                "CREATE TABLE orders (order_id INTEGER PRIMARY KEY AUTOINCREMENT, "
                "robot TEXT NOT NULL, station TEXT NOT NULL, status TEXT NOT NULL, "
                "reason TEXT NOT NULL, submitted_s REAL NOT NULL, started_s REAL NOT NULL, "
                "ended_s REAL NOT NULL, time_limit_s REAL NOT NULL)"
            )
            db.execute("CREATE TABLE locations (robot TEXT PRIMARY KEY, tag INTEGER NOT NULL)")
            db.execute("COMMIT")
        elif row[0] != str(SCHEMA_VERSION):
            raise InputError(
                f"{self.path}: order store version {row[0]} not supported "
                f"(this side has {SCHEMA_VERSION})"
            )
        # added beside the version-1 tables (older stores get it, nothing else changes)
        db.execute(
            "CREATE TABLE IF NOT EXISTS steps (order_id INTEGER PRIMARY KEY, state TEXT NOT NULL, "
            "leg_index INTEGER NOT NULL, leg_count INTEGER NOT NULL, last_tag INTEGER NOT NULL, "
            "updated_s REAL NOT NULL)"
        )

    # --- orders ---------------------------------------------------------------------------------

    def add(
        self, robot: str, station: str, *, submitted_s: float, time_limit_s: float = 0.0
    ) -> StoredOrder:
        """Store a new QUEUED order and return it (committed before this returns).

        Parameters
        ----------
        robot : str
            Robot name.
        station : str
            Station name or tag id as text.
        submitted_s : float
            Clock time of the submission, seconds.
        time_limit_s : float
            Longest run once started (0: the planner's default).

        Returns
        -------
        StoredOrder
            With its new id.
        """
        cursor = self._db.execute(
            "INSERT INTO orders (robot, station, status, reason, submitted_s, started_s, "
            "ended_s, time_limit_s) VALUES (?, ?, 'queued', '', ?, -1, -1, ?)",
            (robot, str(station), float(submitted_s), float(time_limit_s)),
        )
        order_id = cursor.lastrowid
        assert order_id is not None
        return self.get(order_id)

    def get(self, order_id: int) -> StoredOrder:
        """Return order ``order_id``.

        Parameters
        ----------
        order_id : int
            A store id.

        Returns
        -------
        StoredOrder
            The order.

        Raises
        ------
        OrderStoreError
            If there is no such order.
        """
        row = self._db.execute(
            f"SELECT {_COLUMNS} FROM orders WHERE order_id = ?", (int(order_id),)
        ).fetchone()
        if row is None:
            count = self._db.execute("SELECT COUNT(*) FROM orders").fetchone()[0]
            raise OrderStoreError(f"unknown order {order_id}; the store holds {count} orders")
        return StoredOrder(*row)

    def orders(
        self, *, robot: str | None = None, statuses: Iterable[str] | None = None
    ) -> list[StoredOrder]:
        """Return the orders, oldest first, optionally of one robot and some statuses.

        Parameters
        ----------
        robot : str or None
            Only this robot's orders.
        statuses : iterable of str or None
            Only orders with one of these statuses.

        Returns
        -------
        list of StoredOrder
            The orders.
        """
        sql = f"SELECT {_COLUMNS} FROM orders"
        clauses: list[str] = []
        values: list[object] = []
        if robot is not None:
            clauses.append("robot = ?")
            values.append(robot)
        if statuses is not None:
            wanted = [_checked_status(s) for s in statuses]
            clauses.append(f"status IN ({', '.join('?' * len(wanted))})")
            values.extend(wanted)
        if clauses:
            sql += " WHERE " + " AND ".join(clauses)
        rows = self._db.execute(sql + " ORDER BY order_id", values).fetchall()
        return [StoredOrder(*row) for row in rows]

    def mark_running(self, order_id: int, *, started_s: float) -> StoredOrder:
        """Move a QUEUED order to RUNNING (exactly once).

        Parameters
        ----------
        order_id : int
            A store id.
        started_s : float
            Clock time of the start, seconds.

        Returns
        -------
        StoredOrder
            The order, now running.

        Raises
        ------
        OrderStoreError
            If the order is not queued (already started or ended: never run twice).
        """
        cursor = self._db.execute(
            "UPDATE orders SET status = 'running', started_s = ? "
            "WHERE order_id = ? AND status = 'queued'",
            (float(started_s), int(order_id)),
        )
        if cursor.rowcount != 1:
            order = self.get(order_id)
            raise OrderStoreError(f"order {order_id} is {order.status}, not queued: not started")
        return self.get(order_id)

    def finish(self, order_id: int, status: str, reason: str, *, ended_s: float) -> StoredOrder:
        """End an order that has not ended yet.

        Parameters
        ----------
        order_id : int
            A store id.
        status : {"succeeded", "failed", "cancelled"}
            The end.
        reason : str
            Why it failed ("" for success).
        ended_s : float
            Clock time of the end, seconds.

        Returns
        -------
        StoredOrder
            The ended order.

        Raises
        ------
        OrderStoreError
            If the status is not terminal or the order has already ended.
        """
        if status not in TERMINAL_STATUSES:
            raise OrderStoreError(
                f"an order ends as {', '.join(TERMINAL_STATUSES)}, not {status!r}"
            )
        cursor = self._db.execute(
            "UPDATE orders SET status = ?, reason = ?, ended_s = ? "
            "WHERE order_id = ? AND status IN ('queued', 'running')",
            (status, reason, float(ended_s), int(order_id)),
        )
        if cursor.rowcount != 1:
            order = self.get(order_id)
            raise OrderStoreError(f"order {order_id} already ended ({order.status})")
        return self.get(order_id)

    def recover(self, *, now_s: float, reason: str = RESTART_REASON) -> list[StoredOrder]:
        """Fail the orders left RUNNING by a stopped planner; return the QUEUED ones.

        Parameters
        ----------
        now_s : float
            Clock time of the restart, seconds.
        reason : str
            Failure reason of the interrupted orders.

        Returns
        -------
        list of StoredOrder
            The queued orders, oldest first, to be handed to the new planner.
        """
        self._db.execute(
            "UPDATE orders SET status = 'failed', reason = ?, ended_s = ? WHERE status = 'running'",
            (reason, float(now_s)),
        )
        return self.orders(statuses=("queued",))

    def interrupted(self) -> list[tuple[StoredOrder, OrderStep | None]]:
        """Return the orders left RUNNING (by a planner that stopped), with their last steps.

        Returns
        -------
        list of (StoredOrder, OrderStep or None)
            Oldest first; the step is None if none was stored.
        """
        return [(order, self.step(order.order_id)) for order in self.orders(statuses=("running",))]

    def set_step(
        self,
        order_id: int,
        *,
        state: str,
        leg_index: int,
        leg_count: int,
        last_tag: int | None,
        now_s: float,
    ) -> None:
        """Store the step a running order's plan is in (committed at once).

        Parameters
        ----------
        order_id : int
            A store id.
        state : str
            State of the plan machine.
        leg_index, leg_count : int
            The leg driven, the plan's number of legs.
        last_tag : int or None
            Last waypoint passed.
        now_s : float
            Clock time, seconds.
        """
        tag = -1 if last_tag is None else int(last_tag)
        self._db.execute(
            "INSERT INTO steps VALUES (?, ?, ?, ?, ?, ?) ON CONFLICT(order_id) DO UPDATE SET "
            "state = excluded.state, leg_index = excluded.leg_index, "
            "leg_count = excluded.leg_count, last_tag = excluded.last_tag, "
            "updated_s = excluded.updated_s",
            (int(order_id), state, int(leg_index), int(leg_count), tag, float(now_s)),
        )

    def step(self, order_id: int) -> OrderStep | None:
        """Return the last stored step of order ``order_id`` (None if none).

        Parameters
        ----------
        order_id : int
            A store id.

        Returns
        -------
        OrderStep or None
        """
        row = self._db.execute(
            "SELECT order_id, state, leg_index, leg_count, last_tag, updated_s FROM steps "
            "WHERE order_id = ?",
            (int(order_id),),
        ).fetchone()
        return None if row is None else OrderStep(*row)

    # --- robot locations ------------------------------------------------------------------------

    def set_location(self, robot: str, tag: int) -> None:
        """Remember the tag where ``robot`` stands or last passed.

        Parameters
        ----------
        robot : str
            Robot name.
        tag : int
            Tag id.
        """
        self._db.execute(
            "INSERT INTO locations VALUES (?, ?) ON CONFLICT(robot) DO UPDATE SET tag = ?",
            (robot, int(tag), int(tag)),
        )

    def locations(self) -> dict[str, int]:
        """Return every robot's last known tag.

        Returns
        -------
        dict
            Robot name -> tag id.
        """
        return dict(self._db.execute("SELECT robot, tag FROM locations").fetchall())

    def close(self) -> None:
        """Close the database."""
        self._db.close()


def _checked_status(status: str) -> str:
    if status not in STATUSES:
        raise OrderStoreError(f"unknown order status {status!r}; one of {', '.join(STATUSES)}")
    return status
