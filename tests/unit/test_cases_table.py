"""The case table (config/cases.tsv) is read exactly or refused with a line that says why."""

import copy

import pytest
from cathode_dem.cases.table import cases_tsv, read_cases
from cathode_dem.config import ConfigError
from cathode_dem.startup import validate

from tests.conftest import ROOT

HEADER = "case\tfeeding\tcohesion\trpm\tdescription\n"


def _config_without_figures(config: dict) -> dict:
    """The config for a case table in another folder: no figure names its cases."""
    cfg = copy.deepcopy(config)
    cfg["figures"] = {k: ([] if isinstance(v, list) else v) for k, v in cfg["figures"].items()}
    cfg["geometry"]["lab_parameters"] = str(ROOT / "resources" / "extruder_lab.yaml")
    return cfg


def _validate(tmp_path, config, data: bytes) -> list[dict]:
    (tmp_path / "config").mkdir(exist_ok=True)
    (tmp_path / "config" / "cases.tsv").write_bytes(data)
    return validate(_config_without_figures(config), root=tmp_path)


def test_utf8_bom_is_accepted(tmp_path, default_config):
    """Spreadsheet programs save TSV with a byte-order mark; the header must still match."""
    text = HEADER + "C\tside_by_side\tlow\t500\treference\n"
    cases = _validate(tmp_path, default_config, b"\xef\xbb\xbf" + text.encode())
    assert [c["case"] for c in cases] == ["C"]


def test_invisible_header_character_is_shown(tmp_path, default_config):
    """A header that looks right but is not names the column with the character made visible."""
    text = HEADER.replace("case", "case\u00a0", 1) + "C\tside_by_side\tlow\t500\tx\n"
    with pytest.raises(ConfigError) as info:
        _validate(tmp_path, default_config, text.encode())
    message = str(info.value)
    assert "'case\\xa0'" in message, message
    assert "\n" not in message


def test_tab_inside_description_is_refused(tmp_path, default_config):
    text = HEADER + "C\tside_by_side\tlow\t500\ttwo inlets\tside by side\n"
    with pytest.raises(ConfigError) as info:
        _validate(tmp_path, default_config, text.encode())
    message = str(info.value)
    assert "line 2" in message and "tab" in message, message


def test_missing_field_is_refused(tmp_path, default_config):
    text = HEADER + "C\tside_by_side\t500\n"
    with pytest.raises(ConfigError, match="line 2.*3 fields"):
        _validate(tmp_path, default_config, text.encode())


def test_control_character_in_description_is_refused(tmp_path, default_config):
    text = HEADER + "C\tside_by_side\tlow\t500\tpage\x0cbreak\n"
    with pytest.raises(ConfigError, match="line 2.*U\\+000C"):
        _validate(tmp_path, default_config, text.encode())


def test_case_names_differing_only_in_letter_case_are_refused(tmp_path, default_config):
    """C and c collide as results/{study}/sim/C on case-insensitive file systems."""
    text = HEADER + "C\tside_by_side\tlow\t500\tx\nc\tpremix\tlow\t50\ty\n"
    with pytest.raises(ConfigError) as info:
        _validate(tmp_path, default_config, text.encode())
    message = str(info.value)
    assert "'C'" in message and "'c'" in message and "letter case" in message, message


def test_sweep_name_differing_only_in_letter_case_is_refused(tmp_path, default_config):
    text = HEADER + "C\tside_by_side\tlow\t500\tx\nc_rpm100\tpremix\tlow\t50\ty\n"
    cfg = copy.deepcopy(default_config)
    cfg["sweeps"] = [{"base": "C", "parameter": "rpm", "values": [100]}]
    with pytest.raises(ConfigError, match="letter case"):
        _validate(tmp_path, cfg, text.encode())


def test_not_utf8_is_named(tmp_path, default_config):
    text = HEADER + "C\tside_by_side\tlow\t500\tr\u00e9f\u00e9rence\n"
    with pytest.raises(ConfigError, match="UTF-8"):
        _validate(tmp_path, default_config, text.encode("latin-1"))


DESCRIPTIONS = [
    'the "reference": two inlets',
    "a 5\" screw, 'quoted' and \\backslashed\\",
    "  leading and trailing spaces  ",
    "10 \u00b5m LiFePO\u2084 \u2013 unicode",
    "",
    '"',
]


def test_written_case_table_round_trips_exactly(tmp_path, default_config):
    """What rule case_matrix writes reads back as the same cases, descriptions unchanged."""
    rows = [
        f"C{k}\tside_by_side\tlow\t{rpm}\t{text}"
        for k, (rpm, text) in enumerate(
            zip((500, 123.456789012345, 50, 1, 2000, 7), DESCRIPTIONS, strict=True)
        )
    ]
    cases = _validate(tmp_path, default_config, (HEADER + "\n".join(rows) + "\n").encode())
    assert [c["description"] for c in cases] == DESCRIPTIONS
    written = tmp_path / "written.tsv"
    written.write_bytes(cases_tsv(cases).encode("utf-8"))
    again = read_cases(written, _config_without_figures(default_config))
    assert again == cases
    assert cases_tsv(again) == cases_tsv(cases)
