"""Shared fixtures: the repository root and the default configuration."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def load_config(*overlays: str) -> dict:
    """config/config.yaml with preset overlays merged the way snakemake merges them."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for name in overlays:
        _merge(config, yaml.safe_load((ROOT / "config" / name).read_text()))
    return config


def _merge(base: dict, over: dict) -> None:
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value


@pytest.fixture
def default_config() -> dict:
    return copy.deepcopy(load_config())
