"""Nothing from config reaches a shell or a LIGGGHTS deck unvalidated."""

import copy
import re

import pytest
from cathode_dem.config import ConfigError
from cathode_dem.simulate import deck, runplan
from cathode_dem.startup import validate

HOSTILE = ["C; rm -rf ~", "$(touch /tmp/x)", "`id`", "a\nshell echo owned", "../../etc", "C|cat"]
TOKEN = re.compile(
    r"^(==|\*|count\([a-z]+\)|\(step>0\)\*\$\{[a-z_]+\}|[A-Za-z_][A-Za-z0-9_/\[\]\.]*"
    r"|[-+]?\d[\d.eE+-]*|\$\{[a-z_]+\}|&|\"|'|#.*|-?mass\*\d[\d.eE+-]*)$"
)


@pytest.mark.parametrize("value", HOSTILE)
@pytest.mark.parametrize(
    "path",
    ["study.name", "cohesion", "figures.fig3_mixing", "simulation.max_revolutions", "sweeps"],
)
def test_hostile_values_are_rejected(default_config, path, value):
    cfg = copy.deepcopy(default_config)
    if path == "cohesion":
        cfg["cohesion"][value] = cfg["cohesion"]["low"]
    elif path == "figures.fig3_mixing":
        cfg["figures"]["fig3_mixing"] = [value]
    elif path == "sweeps":
        cfg["sweeps"] = [{"base": "C", "parameter": "rpm", "values": [value]}]
    else:
        section, key = path.split(".")
        cfg[section][key] = value
    with pytest.raises(ConfigError):
        validate(cfg)


def test_every_deck_token_is_a_keyword_number_or_fixed_name(default_config, plan_geometry):
    for case in validate(default_config):
        text = deck.render_deck(runplan.build_plan(default_config, case, plan_geometry))
        for line in text.splitlines():
            if line.startswith("#"):
                assert "\n" not in line
                continue
            for token in line.replace('"', ' " ').split():
                assert TOKEN.match(token), f"unexpected token {token!r} in: {line}"


def test_numbers_reach_the_deck_only_as_numbers(default_config, plan_geometry):
    plan = runplan.build_plan(default_config, validate(default_config)[0], plan_geometry)
    plan["dt"] = "1e-7\nshell rm -rf /"
    with pytest.raises(ValueError):
        deck.render_deck(plan)
