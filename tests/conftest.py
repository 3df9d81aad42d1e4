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


@pytest.fixture
def reduced_materials(default_config):
    """The default config's materials (low cohesion) under reductions given as keywords.

    Unnamed reductions are the study's (E/1000, nothing else scaled).
    """
    from cathode_dem import materials as mat

    f = mat.formulation_from_components(
        default_config["formulation"]["components"], default_config["formulation"]["am_components"]
    )
    study = {
        "stiffness_divisor": 1000.0,
        "density_factor": 1.0,
        "gravity_factor": 1.0,
        "cohesion_exponent": 1.0,
        "stiffness_contrast_cap": None,
    }

    def reduce(**reductions):
        return mat.simulated_materials(
            default_config["materials"],
            f,
            default_config["cohesion"]["low"],
            study | reductions,
            9.81,
        )

    return reduce
