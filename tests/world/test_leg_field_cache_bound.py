"""The leg-field cache's memory bound: recent legs within max_bytes, legs in use never evicted."""

from __future__ import annotations

import gc
from pathlib import Path

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.services.field_server import CachedLegFields, FieldServer
from auranav.world import leg_fields
from auranav.world.leg_fields import LegFieldCache
from auranav.world.leg_key import LegKey
from auranav.world.route_graph import RouteGraph
from auranav.world.routes import route


@pytest.fixture(scope="module")
def small_keys(aal_graph: RouteGraph) -> list[LegKey]:
    """Five distinct AAL legs of 0.9 to 2 MB each (computed in well under a second each)."""
    keys: dict[str, LegKey] = {}
    for a, b in (("Stock 1", "Stock 2"), ("Stock 2", "Stock 1")):
        for leg in route(aal_graph, a, b).legs:
            keys[str(leg.key)] = leg.key
    found = [k for k in keys.values() if LegFieldCache(aal_graph).get(k).nbytes < 3e6]
    assert len(found) >= 5
    return found[:5]


@pytest.fixture(scope="module")
def originals(aal_graph: RouteGraph, small_keys: list[LegKey]) -> dict[str, dict[str, np.ndarray]]:
    """Copies of every field array of the small legs, as first computed."""
    out = {}
    for key in small_keys:
        f = leg_fields.compute_leg_fields(aal_graph, key)
        out[str(key)] = {
            "along_vectors": f.along.vectors.copy(),
            "along_mask": f.along.mask.copy(),
            "toward_vectors": f.toward.vectors.copy(),
            "toward_mask": f.toward.mask.copy(),
        }
    return out


def _same_as(fields: leg_fields.LegFields, arrays: dict[str, np.ndarray]) -> bool:
    return (
        np.array_equal(fields.along.vectors, arrays["along_vectors"])
        and np.array_equal(fields.along.mask, arrays["along_mask"])
        and np.array_equal(fields.toward.vectors, arrays["toward_vectors"])
        and np.array_equal(fields.toward.mask, arrays["toward_mask"])
    )


def _size(cache: LegFieldCache, key: LegKey) -> int:
    return cache.get(key).nbytes  # nothing of the leg is held after this returns


def test_the_least_recent_leg_goes_and_the_bound_holds(
    aal_graph: RouteGraph,
    small_keys: list[LegKey],
    originals: dict[str, dict[str, np.ndarray]],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    a, b, c = small_keys[:3]
    sizes = {str(k): _size(LegFieldCache(aal_graph, tmp_path), k) for k in (a, b, c)}
    cache = LegFieldCache(aal_graph, tmp_path, max_bytes=sum(sizes.values()) - 1)  # 2 of 3
    for key in (a, b, c):
        _size(cache, key)
    gc.collect()
    assert a not in cache and b in cache and c in cache and len(cache) == 2
    assert cache.recent_nbytes == cache.nbytes <= cache.max_bytes
    assert (cache.loads, cache.evictions) == (3, 1)

    def fail(*args: object) -> None:
        raise AssertionError("an evicted leg with a disk cache is read back, not computed")

    monkeypatch.setattr(leg_fields, "compute_leg_fields", fail)
    again = cache.get(a)  # read back from disk: identical arrays, and now b is the oldest
    assert cache.loads == 4 and _same_as(again, originals[str(a)])
    assert a in cache and b not in cache and c in cache
    assert cache.recent_nbytes == cache.nbytes <= cache.max_bytes and cache.evictions == 2


def test_a_leg_in_use_survives_any_number_of_newer_legs(
    aal_graph: RouteGraph,
    small_keys: list[LegKey],
    originals: dict[str, dict[str, np.ndarray]],
    tmp_path: Path,
) -> None:
    cache = LegFieldCache(aal_graph, tmp_path, max_bytes=0)  # only the newest leg is recent
    held = cache.get(small_keys[0])
    for key in small_keys[1:]:
        _size(cache, key)
    gc.collect()
    assert small_keys[0] in cache and cache.evictions == len(small_keys) - 1
    assert set(small_keys[1:-1]).isdisjoint(k for k in small_keys if k in cache)
    assert cache.nbytes == held.nbytes + cache.recent_nbytes  # the held leg and the newest
    loads = cache.loads
    assert cache.get(small_keys[0]) is held and cache.loads == loads  # the very object, no read
    assert _same_as(held, originals[str(small_keys[0])])
    del held
    _size(cache, small_keys[-1])  # the newest again: the one held before is neither recent ...
    gc.collect()
    assert small_keys[0] not in cache and len(cache) == 1  # ... nor in use any more: gone


def test_a_memory_only_cache_computes_an_evicted_leg_anew_identically(
    aal_graph: RouteGraph,
    small_keys: list[LegKey],
    originals: dict[str, dict[str, np.ndarray]],
) -> None:
    cache = LegFieldCache(aal_graph, None, max_bytes=0)
    _size(cache, small_keys[0])
    _size(cache, small_keys[1])
    gc.collect()
    assert small_keys[0] not in cache
    again = cache.get(small_keys[0])
    assert cache.loads == 3 and _same_as(again, originals[str(small_keys[0])])


def test_the_bound_holds_over_a_long_mixed_sequence(
    aal_graph: RouteGraph, small_keys: list[LegKey], tmp_path: Path
) -> None:
    for key in small_keys:
        _size(LegFieldCache(aal_graph, tmp_path), key)  # on disk: the sequence reads only
    sizes = {str(k): _size(LegFieldCache(aal_graph, tmp_path), k) for k in small_keys}
    bound = int(2.5 * max(sizes.values()))
    cache = LegFieldCache(aal_graph, tmp_path, max_bytes=bound)
    rng = np.random.default_rng(7)
    held: dict[str, leg_fields.LegFields] = {}
    for _ in range(120):
        key = small_keys[int(rng.integers(len(small_keys)))]
        text = str(key)
        if text in held and rng.random() < 0.5:
            del held[text]  # the holder lets go
        elif text not in held and rng.random() < 0.2 and len(held) < 2:
            held[text] = cache.get(key)
        else:
            _size(cache, key)
        assert cache.recent_nbytes <= bound  # (no cycles: a leg let go is freed at once)
        assert all(cache.get(k) is f for k, f in held.items())  # in use: the very object
        assert cache.nbytes <= bound + sum(f.nbytes for f in held.values())
    assert cache.evictions > 0 and cache.loads > len(small_keys)


def test_max_bytes_is_checked(aal_graph: RouteGraph) -> None:
    for bad in (-1, 1.5, True, "64"):
        with pytest.raises(InputError, match="max_bytes of a leg-field cache must be an integer"):
            LegFieldCache(aal_graph, None, max_bytes=bad)  # type: ignore[arg-type]


def test_served_fields_keep_their_leg_in_use_until_let_go(
    aal_graph: RouteGraph,
    small_keys: list[LegKey],
    originals: dict[str, dict[str, np.ndarray]],
    tmp_path: Path,
) -> None:
    cache = LegFieldCache(aal_graph, tmp_path, max_bytes=0)
    server = FieldServer.of_cache(cache)
    first, other = str(small_keys[0]), str(small_keys[1])
    driven = server.fields(first)  # a schema driving the leg holds its fields
    assert isinstance(driven, CachedLegFields) and driven.band_m == small_keys[0].band_m
    assert server.fields(first) is driven  # a second schema on the leg: the same object
    for key in small_keys[1:]:
        server.fields(str(key))
    gc.collect()
    assert small_keys[0] in cache and server.fields(first) is driven
    assert driven.along is cache.get(first).along and _same_as(driven.cached, originals[first])
    assert server.describe(other).nbytes == cache.get(other).nbytes
    del driven
    server.fields(str(small_keys[-1]))
    gc.collect()
    assert small_keys[0] not in cache  # let go and not recent: evicted
    assert _same_as(server.fields(first).cached, originals[first])  # served again: identical
