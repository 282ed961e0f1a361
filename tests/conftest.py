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
