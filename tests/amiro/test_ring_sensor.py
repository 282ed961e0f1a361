import pytest

from auranav.amiro.ring_sensor import ring_distance_at, ring_response_ticks, ring_ticks_at


def test_fit_values_of_design_section_4() -> None:
    assert ring_ticks_at(0.05) == pytest.approx(0.9427 / 0.05**2 - 16.25)
    assert ring_ticks_at(0.10) == pytest.approx(78.0, abs=0.1)
    assert ring_ticks_at(0.001) == 65535.0
    assert ring_ticks_at(0.5) == 0.0


def test_inverse_and_attenuation() -> None:
    for d in (0.02, 0.07, 0.2):
        assert ring_distance_at(ring_ticks_at(d)) == pytest.approx(d)
    on_axis = float(ring_response_ticks(0.05))
    assert float(ring_response_ticks(0.05, 0.3)) == pytest.approx(
        on_axis * abs(__import__("math").cos(1.2365 * 0.3))
    )
    assert float(ring_response_ticks(0.05, 1.4)) == 0.0


def test_bad_values_are_named() -> None:
    with pytest.raises(ValueError, match="positive number of metres, got -1"):
        ring_ticks_at(-1.0)
    with pytest.raises(ValueError, match="above -16.25 ticks"):
        ring_distance_at(-20.0)
