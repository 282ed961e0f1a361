import numpy as np
import pytest

from auranav.fields.grid_frame import GridFrame
from auranav.fields.vector_field import VectorField
from auranav.services.field_server import FieldServer, LegFields, UnknownLegKey


def straight_leg() -> LegFields:
    frame = GridFrame(20, 40, 0.005)
    mask = np.zeros((20, 40), bool)
    mask[5:15, :] = True
    along = np.zeros((20, 40, 2), np.float32)
    along[mask] = (1.0, 0.0)
    return LegFields(VectorField(along, mask, frame), VectorField(along * 0, mask, frame), 0.025)


def test_known_key_gives_its_fields_and_description():
    leg = straight_leg()
    server = FieldServer({"k1": leg})
    assert server.fields("k1") is leg
    answer = server.describe("k1")
    assert answer.leg_key == "k1" and answer.band_m == 0.025
    assert answer.nbytes == leg.along.nbytes + leg.toward.nbytes


def test_unknown_key_is_an_error_never_a_zero_field():
    server = FieldServer({"k1": straight_leg()})
    with pytest.raises(
        UnknownLegKey, match="no fields for leg key 'k2' \\(the server knows 1 legs\\)"
    ):
        server.fields("k2")


def test_callable_cache():
    calls = []

    def build(key):
        calls.append(key)
        if key != "k1":
            raise KeyError(key)
        return straight_leg()

    server = FieldServer(build)
    assert server.fields("k1").band_m == 0.025
    with pytest.raises(UnknownLegKey):
        server.describe("nope")
    assert calls == ["k1", "nope"]
