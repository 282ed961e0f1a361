"""Every module of the package imports (a renamed module must not leave a lazy import behind)."""

from __future__ import annotations

import importlib
import pkgutil

import pytest

import auranav

MODULES = sorted(
    info.name for info in pkgutil.walk_packages(auranav.__path__, prefix="auranav.")
)


def test_the_package_has_its_layers() -> None:
    for layer in ("fields", "world", "bus", "sim", "services", "schemas", "planning", "scenario"):
        assert f"auranav.{layer}" in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_module_imports(name: str) -> None:
    importlib.import_module(name)
