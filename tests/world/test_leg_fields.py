from __future__ import annotations

import time
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.world import leg_fields
from auranav.world.leg_fields import LegFieldCache, compute_leg_fields
from auranav.world.leg_key import LegFieldParams, LegKey
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import RouteGraph
from auranav.world.routes import Leg, RouteParams, leg_polyline, route
from auranav.world.world import World


@pytest.fixture(scope="module")
def short_leg(aal_graph: RouteGraph) -> Leg:
    legs = route(aal_graph, "Stock 1", "Stock 2").legs
    leg = legs[1]
    assert (leg.kind, leg.start_tag.id if leg.start_tag else None, leg.end_tag.id) == (
        LegKind.TRANSIT,
        1002,
        2001,
    )
    return leg


def test_key_string_round_trip_and_identity(short_leg: Leg, aal_world: World) -> None:
    key = short_leg.key
    text = str(key)
    assert LegKey.parse(text) == key and str(LegKey.parse(text)) == text
    assert key.world_hash == aal_world.content_hash and "t" not in key.digest.strip(
        "0123456789abcdef"
    )
    assert len(key.digest) == 24
    other = LegKey(key.world_hash, key.path, key.start_m, key.end_m, 0.2, key.fields)
    assert other != key and other.digest != key.digest
    thesis = LegKey(
        key.world_hash,
        key.path,
        key.start_m,
        key.end_m,
        key.band_m,
        LegFieldParams(toward_profile="constant"),
    )
    assert thesis.digest != key.digest
    with pytest.raises(InputError, match="not a leg key"):
        LegKey.parse("leg/1 world=zz")
    with pytest.raises(InputError, match="start_m < end_m"):
        LegKey(key.world_hash, key.path, 1.0, 0.5, 0.1)


def test_key_rebuilds_the_leg_polyline(aal_graph: RouteGraph, short_leg: Leg) -> None:
    again = leg_polyline(aal_graph, LegKey.parse(str(short_leg.key)))
    assert again.shape == short_leg.polyline_m.shape
    assert np.allclose(again, short_leg.polyline_m, atol=2e-4)


def test_leg_fields_follow_the_leg_and_are_cropped(aal_graph: RouteGraph, short_leg: Leg) -> None:
    fields = compute_leg_fields(aal_graph, short_leg.key)
    h, w = aal_graph.world.frame.shape
    for f in (fields.along, fields.toward):
        assert f.frame.height * f.frame.width < 0.02 * h * w
    p = short_leg.polyline_m
    tangent = p[len(p) // 2 + 4] - p[len(p) // 2 - 4]
    tangent /= np.linalg.norm(tangent)
    mid = p[len(p) // 2]
    v = fields.along.at(mid)
    assert abs(np.linalg.norm(v) - 2.5) < 0.05 and np.dot(v, tangent) / 2.5 > 0.98
    normal = np.array([-tangent[1], tangent[0]])
    pull = fields.toward.at(mid + 0.05 * normal)
    assert np.dot(pull, -normal) > 0.9 * np.linalg.norm(pull) > 0
    assert not fields.toward.contains(mid + 0.2 * normal)  # outside the 0.15 m band


def test_cache_memory_disk_and_corrupt_file(
    aal_graph: RouteGraph, short_leg: Leg, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cache = LegFieldCache(aal_graph, tmp_path)
    first = cache.get(short_leg)
    assert cache.get(str(short_leg.key)) is first and len(cache) == 1
    path = cache.path_of(short_leg.key)
    assert path is not None and path.is_file() and not list(tmp_path.glob("*.tmp"))

    def fail(*args: object) -> None:
        raise AssertionError("should come from disk")

    monkeypatch.setattr(leg_fields, "compute_leg_fields", fail)
    second = LegFieldCache(aal_graph, tmp_path).get(short_leg.key)
    assert np.array_equal(second.along.vectors, first.along.vectors)
    assert second.toward.frame == first.toward.frame
    monkeypatch.undo()
    path.write_bytes(b"garbage")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        third = LegFieldCache(aal_graph, tmp_path).get(short_leg.key)
    assert any("recomputing leg fields" in str(w.message) for w in caught)
    assert np.array_equal(third.along.mask, first.along.mask)
    with np.load(path, allow_pickle=False) as data:
        assert str(data["key"]) == str(short_leg.key)


def test_cache_files_are_uncompressed_and_compressed_ones_still_load(
    aal_graph: RouteGraph, short_leg: Leg, tmp_path: Path
) -> None:
    cache = LegFieldCache(aal_graph, tmp_path)
    first = cache.get(short_leg)
    path = cache.path_of(short_leg.key)
    assert path is not None
    with zipfile.ZipFile(path) as archive:
        assert {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_STORED}
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    np.savez_compressed(path, **arrays)  # the format written before
    again = LegFieldCache(aal_graph, tmp_path).get(short_leg.key)
    assert np.array_equal(again.toward.vectors, first.toward.vectors)
    assert np.array_equal(again.along.mask, first.along.mask)
    with zipfile.ZipFile(path) as archive:  # stored anew in the current format
        assert {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_STORED}


def test_preload_makes_legs_resident_once(
    aal_graph: RouteGraph, short_leg: Leg, monkeypatch: pytest.MonkeyPatch
) -> None:
    legs = route(aal_graph, "Stock 1", "Stock 2").legs
    cache = LegFieldCache(aal_graph, None)
    assert cache.preload([short_leg, str(short_leg.key)]) == 1
    assert cache.preload(leg.key for leg in legs) == len({str(leg.key) for leg in legs}) - 1

    def fail(*args: object) -> None:
        raise AssertionError("should be resident")

    monkeypatch.setattr(leg_fields, "compute_leg_fields", fail)
    assert all(cache.get(leg) is cache.get(leg.key) for leg in legs)
    assert cache.preload(legs) == 0


def test_cache_refuses_a_key_of_another_world(aal_graph: RouteGraph, short_leg: Leg) -> None:
    key = short_leg.key
    foreign = LegKey("0" * 64, key.path, key.start_m, key.end_m, key.band_m)
    with pytest.raises(InputError, match="leg key is for world 000000000000"):
        LegFieldCache(aal_graph, None).get(foreign)


def test_all_aal_legs_resident_under_300_mb(aal_graph: RouteGraph, aal_world: World) -> None:
    legs = {}
    for a in aal_world.stations:
        for b in aal_world.stations:
            for leg in route(aal_graph, a, b, RouteParams()).legs:
                legs[str(leg.key)] = leg
    cache = LegFieldCache(aal_graph, None)
    start = time.perf_counter()
    for leg in legs.values():
        cache.get(leg)
    elapsed = time.perf_counter() - start
    assert len(cache) == 20
    assert cache.nbytes < 300e6
    print(f"\n20 AAL legs: {cache.nbytes / 1e6:.1f} MB resident, computed in {elapsed:.1f} s")
