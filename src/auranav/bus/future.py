"""A future that never blocks: the outcome of a service call, filled in by message delivery.

There is no ``result(timeout)`` that waits: waiting is the executor's job (it delivers the
reply or fires the timeout on the bus's clock). Ask :meth:`Future.done` first, or run the
executor with ``run_until_done(future.done, timeout_s=...)``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

from auranav.bus.errors import NotDoneError

T = TypeVar("T")


class Future(Generic[T]):
    """The eventual value (or error) of an operation on the bus.

    Parameters
    ----------
    description : str
        What the future stands for (used in error messages), e.g. ``"call of /beacon/query"``.
    """

    __slots__ = ("description", "_done", "_result", "_exception", "_callbacks")

    def __init__(self, description: str) -> None:
        self.description = description
        self._done = False
        self._result: T | None = None
        self._exception: BaseException | None = None
        self._callbacks: list[Callable[[Future[T]], None]] = []

    def done(self) -> bool:
        """Return whether a result or an error has arrived.

        Returns
        -------
        bool
            True once resolved.
        """
        return self._done

    def result(self) -> T:
        """Return the result, or raise the error the operation ended with.

        Returns
        -------
        T
            The value.

        Raises
        ------
        NotDoneError
            If nothing has arrived yet (this never waits).
        Exception
            The operation's error (e.g. ``ServiceError``, ``ServiceTimeout``).
        """
        if not self._done:
            raise NotDoneError(f"{self.description} has not completed yet")
        if self._exception is not None:
            raise self._exception
        return self._result  # type: ignore[return-value]

    def exception(self) -> BaseException | None:
        """Return the error the operation ended with, ``None`` on success.

        Returns
        -------
        BaseException or None
            The error.

        Raises
        ------
        NotDoneError
            If nothing has arrived yet.
        """
        if not self._done:
            raise NotDoneError(f"{self.description} has not completed yet")
        return self._exception

    def add_done_callback(self, callback: Callable[[Future[T]], None]) -> None:
        """Call ``callback(future)`` once resolved (at once if already resolved).

        Parameters
        ----------
        callback : callable
            Called with this future.
        """
        if self._done:
            callback(self)
        else:
            self._callbacks.append(callback)

    def set_result(self, value: T) -> None:
        """Resolve with ``value`` (for the bus's own use).

        Parameters
        ----------
        value : T
            The result.
        """
        self._resolve(value, None)

    def set_exception(self, exception: BaseException) -> None:
        """Resolve with an error (for the bus's own use).

        Parameters
        ----------
        exception : BaseException
            The error :meth:`result` will raise.
        """
        self._resolve(None, exception)

    def _resolve(self, value: T | None, exception: BaseException | None) -> None:
        if self._done:
            raise RuntimeError(f"{self.description} was resolved twice")
        self._done = True
        self._result = value
        self._exception = exception
        callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback(self)

    def __repr__(self) -> str:
        if not self._done:
            state = "pending"
        elif self._exception is not None:
            state = f"failed: {self._exception}"
        else:
            state = f"done: {self._result!r}"
        return f"<Future {self.description}: {state}>"
