"""A live view running: the fleet feed's worker thread plus the web server's event-loop thread.

``auranav run --view`` and ``auranav view`` build a :class:`LiveView`, :meth:`LiveView.start` it,
print its address and :meth:`LiveView.wait` until Ctrl-C (or the fleet's worker ends); tests do
the same and :meth:`LiveView.stop` it.
"""

from __future__ import annotations

import asyncio
import threading
import time

from auranav.errors import AuranavError
from auranav.view.fleet_feed import FleetFeed
from auranav.view.server import ViewServer

START_TIMEOUT_S = 30.0
"""Longest wait for the server to listen, seconds."""


class LiveView:
    """Run a feed and its web server until stopped.

    Parameters
    ----------
    feed : FleetFeed
        The fleet (not started).
    server : ViewServer
        The server of that feed.
    """

    def __init__(self, feed: FleetFeed, server: ViewServer) -> None:
        self.feed = feed
        self.server = server
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._stopped: asyncio.Event | None = None
        self._error: BaseException | None = None

    @property
    def url(self) -> str:
        """The page's address (after :meth:`start`)."""
        return self.server.url

    def start(self) -> None:
        """Start the feed and the server; return once the server listens.

        Raises
        ------
        AuranavError
            The server could not listen (its one-line reason).
        """
        self.feed.start()
        self._thread = threading.Thread(target=self._serve, name="view-server", daemon=True)
        self._thread.start()
        if not self._ready.wait(START_TIMEOUT_S):
            self.stop()
            raise AuranavError(f"the web server did not start within {START_TIMEOUT_S:g} s")
        if self._error is not None:
            error = self._error
            self.feed.stop()
            if isinstance(error, AuranavError):
                raise error
            raise AuranavError(f"the web server failed: {error}")

    def _serve(self) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._main())
        except BaseException as error:  # reported by start()
            self._error = error
            self._ready.set()
        finally:
            loop.close()

    async def _main(self) -> None:
        self._stopped = asyncio.Event()
        await self.server.start()
        self._ready.set()
        try:
            await self._stopped.wait()
        finally:
            await self.server.stop()

    def wait(self) -> None:
        """Block until the fleet's worker ends or Ctrl-C; then stop everything."""
        try:
            while self.feed.running:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def stop(self) -> None:
        """Stop the server and the feed (idempotent)."""
        loop, stopped = self._loop, self._stopped
        if loop is not None and stopped is not None and not loop.is_closed():
            try:
                loop.call_soon_threadsafe(stopped.set)
            except RuntimeError:
                pass  # the loop has just closed
        if self._thread is not None:
            self._thread.join(10.0)
        self.feed.stop()
