"""Shared test set-up: headless matplotlib and the location of the shared reference data."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

_REPO = Path(__file__).resolve().parents[1]


def _aal_data_dir() -> Path | None:
    """Return the shared AAL reference data folder (GPL-3.0, never copied into the repo)."""
    candidates = [
        os.environ.get("AURANAV_AAL_DATA", ""),
        _REPO.parent / "shared" / "data" / "aal",
        "/work/shared/data/aal",
    ]
    for candidate in candidates:
        if candidate and (Path(candidate) / "aal" / "assembly_line.png").is_file():
            return Path(candidate)
    return None


@pytest.fixture(scope="session")
def aal_data() -> Path:
    """The folder ``shared/data/aal``; skips the test with the reason when it is absent."""
    found = _aal_data_dir()
    if found is None:
        pytest.skip("shared AAL reference data not found (set AURANAV_AAL_DATA to shared/data/aal)")
    return found


@pytest.fixture(autouse=True, scope="session")
def _private_leg_cache(tmp_path_factory: pytest.TempPathFactory) -> object:
    """Give the test session its own leg-field cache, so tests never read or fill ~/.cache."""
    previous = os.environ.get("AURANAV_CACHE")
    os.environ["AURANAV_CACHE"] = str(tmp_path_factory.mktemp("auranav-cache"))
    yield None
    if previous is None:
        os.environ.pop("AURANAV_CACHE", None)
    else:
        os.environ["AURANAV_CACHE"] = previous
