"""Shared fixtures: the repository root, the preset configurations and a synthetic study."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml
from cathode_dem.config import deep_merge

ROOT = Path(__file__).resolve().parents[1]


def load_config(*overlays: str) -> dict:
    """config/config.yaml with preset overlays merged the way snakemake merges them."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for name in overlays:
        config = deep_merge(config, yaml.safe_load((ROOT / "config" / name).read_text()))
    return config


@pytest.fixture
def default_config() -> dict:
    """The default preset (a fresh copy per test)."""
    return load_config()


@pytest.fixture(scope="session")
def synthetic_study(tmp_path_factory: pytest.TempPathFactory) -> SimpleNamespace:
    """Every input of the figures stage for the smoke preset's case matrix.

    ``root`` (like ``results/{study}``), ``config`` and ``cases`` (``{name: entry}``);
    see tests/synthetic_study.py. Written once per session (about 20 s).
    """
    from tests.synthetic_study import write_synthetic_study

    config = load_config("smoke.yaml")
    root = tmp_path_factory.mktemp("synthetic_study")
    cases = write_synthetic_study(root, config)
    return SimpleNamespace(root=root, config=config, cases={c["case"]: c for c in cases})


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
