"""The field server: leg key -> the leg's two vector fields, from the cache.

Arrays never cross the bus. :meth:`FieldServer.describe` answers whether a key is known and
what its fields are (band, size) as a bus message (:class:`FieldAnswer`); the arrays themselves
are handed out by :meth:`FieldServer.fields` to schemas in the same process (the cache is
shared), or by a cache the other process opens itself. An unknown key is an error
(:class:`UnknownLegKey`), never a zero field.

:meth:`FieldServer.of_cache` serves a :class:`~auranav.world.leg_fields.LegFieldCache`: the
fields it hands out keep their leg in use in the cache for as long as a schema holds them, so
the cache's bound never evicts a leg being driven, and two schemas on one leg share one object.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

from auranav.bus.messages import Message
from auranav.errors import InputError
from auranav.fields.vector_field import VectorField
from auranav.world import leg_fields as world_leg_fields


@dataclass(frozen=True)
class LegFields:
    """The two fields of one leg.

    Parameters
    ----------
    along : VectorField
        Points along the path in the travel direction (move-to-target).
    toward : VectorField
        Points to the path's centre line inside the tolerance band (stay-on-path).
    band_m : float
        Half-width of the tolerance band, in metres.
    """

    along: VectorField
    toward: VectorField
    band_m: float


@dataclass(frozen=True)
class CachedLegFields(LegFields):
    """The fields of one leg as served from a leg-field cache, holding the cache's entry.

    While this object is referenced, its leg is in use in the cache it came from (never
    evicted, served again as the same object).

    Parameters
    ----------
    along, toward, band_m
        As :class:`LegFields`.
    cached : auranav.world.leg_fields.LegFields
        The cache's entry (its key and the very same two fields).
    """

    cached: world_leg_fields.LegFields = field(compare=False, repr=False)


class _CacheView:
    """Serve a leg-field cache by key text, one object per leg in use."""

    def __init__(self, cache: world_leg_fields.LegFieldCache) -> None:
        self.cache = cache
        self._served: weakref.WeakValueDictionary[str, CachedLegFields] = (
            weakref.WeakValueDictionary()
        )

    def __call__(self, leg_key: str) -> LegFields:
        cached = self.cache.get(leg_key)
        found = self._served.get(leg_key)
        if found is None or found.cached is not cached:
            found = CachedLegFields(cached.along, cached.toward, cached.key.band_m, cached)
            self._served[leg_key] = found
        return found


class FieldSource(Protocol):
    """What a schema needs from the field server: the fields of a leg key."""

    def fields(self, leg_key: str) -> LegFields:
        """Return the fields of ``leg_key``; raise :class:`UnknownLegKey` if there are none."""
        ...


class UnknownLegKey(InputError):
    """A leg key the field server has no fields for.

    Parameters
    ----------
    leg_key : str
        The key asked for.
    known : int
        How many keys the server knows.
    """

    def __init__(self, leg_key: str, known: int) -> None:
        self.leg_key = leg_key
        super().__init__(f"no fields for leg key {leg_key!r} (the server knows {known} legs)")


@dataclass(frozen=True, slots=True)
class FieldQuery(Message):
    """Request of ``describe``: a leg key."""

    TYPE_NAME: ClassVar[str] = "fields.FieldQuery"
    leg_key: str


@dataclass(frozen=True, slots=True)
class FieldAnswer(Message):
    """Reply of ``describe``: the key's band and memory size (the arrays stay in the cache)."""

    TYPE_NAME: ClassVar[str] = "fields.FieldAnswer"
    leg_key: str
    band_m: float
    nbytes: int


FIELD_MESSAGE_TYPES: tuple[type[Message], ...] = (FieldQuery, FieldAnswer)
"""Message types of the field server's service."""


class FieldServer:
    """Hand out the fields of leg keys from a cache.

    Parameters
    ----------
    cache : mapping or callable
        Either a mapping ``leg key -> LegFields`` or a function computing (and caching) them,
        which raises ``KeyError`` or :class:`InputError` for a key it cannot build.
    """

    def __init__(self, cache: Mapping[str, LegFields] | Callable[[str], LegFields]) -> None:
        self._cache = cache

    @classmethod
    def of_cache(cls, cache: world_leg_fields.LegFieldCache) -> FieldServer:
        """Return a server of a leg-field cache's legs by key text.

        The fields handed out are :class:`CachedLegFields`: a leg stays resident in the cache
        (in use) while any holder keeps them; the cache's bound applies to the rest.

        Parameters
        ----------
        cache : LegFieldCache
            The world's cache (keys of another world are unknown keys).

        Returns
        -------
        FieldServer
        """
        return cls(_CacheView(cache))

    def _known(self) -> int:
        if isinstance(self._cache, Mapping):
            return len(self._cache)
        if isinstance(self._cache, _CacheView):
            return len(self._cache.cache)
        return -1

    def fields(self, leg_key: str) -> LegFields:
        """Return the fields of ``leg_key``.

        Parameters
        ----------
        leg_key : str
            Stable string form of a leg key.

        Returns
        -------
        LegFields
        """
        try:
            found = (
                self._cache[leg_key] if isinstance(self._cache, Mapping) else self._cache(leg_key)
            )
        except (KeyError, InputError):
            raise UnknownLegKey(leg_key, self._known()) from None
        if not isinstance(found, LegFields):
            raise TypeError(f"the field cache returned {type(found).__name__} for {leg_key!r}")
        return found

    def describe(self, leg_key: str) -> FieldAnswer:
        """Return the bus answer for ``leg_key`` (its band and size).

        Parameters
        ----------
        leg_key : str
            Stable string form of a leg key.

        Returns
        -------
        FieldAnswer
        """
        found = self.fields(leg_key)
        return FieldAnswer(leg_key, found.band_m, found.along.nbytes + found.toward.nbytes)
