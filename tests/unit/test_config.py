"""Configuration mistakes are rejected with one line naming the key, value and what is allowed."""

import copy
import shutil
import subprocess

import pytest
from cathode_dem.config import ConfigError
from cathode_dem.startup import stop_window_warnings, validate

from tests.conftest import ROOT, load_config


def _set(path, value):
    def apply(cfg):
        node = cfg
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value

    return apply


def _delete(path):
    def apply(cfg):
        node = cfg
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]

    return apply


CONFIG_MISTAKES = {
    "too few RDF bins": (
        _set("structure.rdf_bins", 2),
        ["structure.rdf_bins", "2", ">= 5"],
    ),
    "mixing cell of zero size": (
        _set("structure.mixing_cell_am_diameters", 0),
        ["structure.mixing_cell_am_diameters", "0"],
    ),
    "poisson above 0.5": (
        _set("materials.AM.poisson_ratio", 0.7),
        ["materials.AM.poisson_ratio = 0.7", "must be in [0, 0.5]", "incompressible"],
    ),
    "poisson negative": (
        _set("materials.BC.poisson_ratio", -0.1),
        ["materials.BC.poisson_ratio = -0.1", "must be in [0, 0.5]"],
    ),
    "restitution too low": (
        _set("contact.restitution.AM-BC", 0.01),
        ["contact.restitution.AM-BC = 0.01", "must be in (0.05, 1]", "LIGGGHTS"],
    ),
    "restitution above 1": (
        _set("contact.restitution.AM-AM", 1.5),
        ["contact.restitution.AM-AM = 1.5", "must be in (0.05, 1]"],
    ),
    "feed that offers nothing": (
        _set("feed.flood_factor", 0),
        ["feed.flood_factor = 0", "must be > 0"],
    ),
    "negative CED": (
        _set("cohesion.low.BC-BC", -5.0),
        ["cohesion.low.BC-BC = -5.0", "must be in [0, 1e+08]"],
    ),
    # physical ranges (config/schema/config.schema.yaml): key, value, range and its reason
    "AM stiffer than diamond": (
        _set("materials.AM.youngs_modulus", 1.0e30),
        ["materials.AM.youngs_modulus = 1e+30", "must be in [1000, 1.2e+12]", "diamond"],
    ),
    "wall softer than a gel": (
        _set("materials.wall.youngs_modulus", 10.0),
        ["materials.wall.youngs_modulus = 10.0", "must be in [1000, 1.2e+12]", "gel"],
    ),
    "wall poisson above 0.5": (
        _set("materials.wall.poisson_ratio", 0.6),
        ["materials.wall.poisson_ratio = 0.6", "must be in [0, 0.5]"],
    ),
    "component denser than osmium": (
        _set("formulation.components.LFP.density", 3.51e6),
        ["formulation.components.LFP.density = 3510000.0", "[0.1, 22600]", "osmium"],
    ),
    "component lighter than an aerogel": (
        _set("formulation.components.PP.density", 0.0009),
        ["formulation.components.PP.density = 0.0009", "[0.1, 22600]", "aerogel"],
    ),
    "diameter in nanometres": (
        _set("materials.BC.diameter", 5.0e-9),
        ["materials.BC.diameter = 5e-09", "must be in [1e-07, 0.001]", "carbon aggregates"],
    ),
    "diameter in millimetres written as metres": (
        _set("materials.AM.diameter", 10.0),
        ["materials.AM.diameter = 10.0", "must be in [1e-07, 0.001]"],
    ),
    "friction above 1.5": (
        _set("contact.friction.AM-AM", 5.0),
        ["contact.friction.AM-AM = 5.0", "must be in [0, 1.5]", "Coulomb"],
    ),
    "negative friction": (
        _set("contact.friction.BC-wall", -0.2),
        ["contact.friction.BC-wall = -0.2", "must be in [0, 1.5]"],
    ),
    "rolling friction above 0.5": (
        _set("contact.rolling_friction.AM-AM", 0.8),
        ["contact.rolling_friction.AM-AM = 0.8", "must be in [0, 0.5]", "rolls"],
    ),
    "CED above a binder's strength": (
        _set("cohesion.high.AM-BC", 1.5e9),
        ["cohesion.high.AM-BC = 1500000000.0", "must be in [0, 1e+08]", "tensile strength"],
    ),
    "conductivity above silver's": (
        _set("properties.conductivity_bc", 1.0e10),
        ["properties.conductivity_bc = 10000000000.0", "must be in [0, 1e+08]", "silver"],
    ),
    "gravity of a neutron star": (
        _set("simulation.gravity", 1.0e12),
        ["simulation.gravity = 1000000000000.0", "must be in [0, 100]", "Earth"],
    ),
    "missing material parameter": (
        _delete("materials.AM.youngs_modulus"),
        ["materials.AM", "youngs_modulus"],
    ),
    "missing pair": (_delete("contact.friction.BC-wall"), ["contact.friction", "BC-wall"]),
    "time-step fraction above 1": (
        _set("simulation.rayleigh_fraction", 1.5),
        ["simulation.rayleigh_fraction", "1.5", "<= 1"],
    ),
    "zero time-step fraction": (
        _set("simulation.rayleigh_fraction", 0),
        ["simulation.rayleigh_fraction", "> 0"],
    ),
    "string for a number": (
        _set("simulation.max_revolutions", "long"),
        ["simulation.max_revolutions", "'long'", "number"],
    ),
    "yaml exponent as text": (
        _set("reductions.stiffness_divisor", "1.0e5"),
        ["reductions.stiffness_divisor", "1.0e+5"],
    ),
    "unknown top-level key": (_set("simulaton", {}), ["unknown key 'simulaton'"]),
    "unknown nested key (typo)": (
        _set("simulation.max_tme", 1.0),
        ["unknown key 'max_tme'", "simulation"],
    ),
    "mass fractions do not sum to 1": (
        _set("formulation.components.PP.mass_fraction", 0.5),
        ["formulation.components", "sum to 1"],
    ),
    "negative outlet": (
        _set("geometry.outlet_diameter", -6e-5),
        ["geometry.outlet_diameter", "> 0"],
    ),
    "outlet narrower than two AM": (
        _set("geometry.outlet_diameter", 1.5e-5),
        ["geometry.outlet_diameter", "two AM diameters"],
    ),
    "section margins longer than the filament": (
        _set("section.end_margin_diameters", 20.0),
        ["section.end_margin_diameters", "filament"],
    ),
    "keep fraction above 1": (
        _set("geometry.keep_length_fraction", 1.2),
        ["geometry.keep_length_fraction", "<= 1"],
    ),
    "zero mpi ranks": (_set("simulation.mpi_ranks", 0), ["simulation.mpi_ranks", ">= 1"]),
    "float mpi ranks": (_set("simulation.mpi_ranks", 1.5), ["simulation.mpi_ranks", "integer"]),
    "figure naming unknown case": (
        _set("figures.fig5_cohesion", ["C", "Z"]),
        ["figures.fig5_cohesion", "'Z'", "not in the case matrix"],
    ),
    "bad study name": (_set("study.name", "my study/1"), ["study.name", "must match"]),
    "unknown preset": (_set("study.preset", "huge"), ["study.preset", "one of"]),
    "stiffness divisor below 1": (
        _set("reductions.stiffness_divisor", 0.5),
        ["reductions.stiffness_divisor", ">= 1"],
    ),
    "sweep of unknown base": (
        _set("sweeps", [{"base": "Q", "parameter": "rpm", "values": [100]}]),
        ["sweeps.0.base", "'Q'"],
    ),
    "sweep with zero rpm": (
        _set("sweeps", [{"base": "C", "parameter": "rpm", "values": [0]}]),
        ["rpm", "> 0"],
    ),
    "BC larger than AM": (_set("materials.BC.diameter", 2e-5), ["materials.BC.diameter", "AM"]),
    "crammer strength of an unknown set": (
        _set("feed.crammer_strength_of", "medium"),
        ["feed.crammer_strength_of = 'medium'", "not a cohesion set", "low"],
    ),
    "held feed tolerance zero": (
        _set("feed.hold_formulation_within", 0.0),
        ["feed.hold_formulation_within = 0.0", "(0, 0.5]"],
    ),
}

CASE_MISTAKES = {
    "negative rpm": ("C\tside_by_side\tlow\t-50\tx", ["rpm = '-50'", "> 0"]),
    "zero rpm": ("C\tside_by_side\tlow\t0\tx", ["rpm = '0'", "> 0"]),
    "rpm not a number": ("C\tside_by_side\tlow\tfast\tx", ["rpm = 'fast'", "number"]),
    "unknown feeding": ("C\tshaken\tlow\t500\tx", ["feeding = 'shaken'", "premix"]),
    "unknown cohesion set": ("C\tpremix\tmedium\t500\tx", ["cohesion = 'medium'", "low"]),
    "case name with space": ("my case\tpremix\tlow\t500\tx", ["case = 'my case'", "no spaces"]),
    "case name with shell chars": ("C;rm -rf ~\tpremix\tlow\t500\tx", ["case = 'C;rm -rf ~'"]),
    "case name with path separator": ("../C\tpremix\tlow\t500\tx", ["case = '../C'"]),
}

HEADER = "case\tfeeding\tcohesion\trpm\tdescription\n"


@pytest.mark.parametrize("name", sorted(CONFIG_MISTAKES))
def test_config_mistake_is_named(name, default_config):
    mutate, expected = CONFIG_MISTAKES[name]
    cfg = copy.deepcopy(default_config)
    mutate(cfg)
    with pytest.raises(ConfigError) as info:
        validate(cfg)
    message = str(info.value)
    assert "\n" not in message
    for text in expected:
        assert text in message, message


@pytest.mark.parametrize("name", sorted(CASE_MISTAKES))
def test_case_matrix_mistake_is_named(name, tmp_path, default_config):
    row, expected = CASE_MISTAKES[name]
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "cases.tsv").write_text(HEADER + row + "\n")
    cfg = copy.deepcopy(default_config)
    cfg["figures"] = {k: ([] if isinstance(v, list) else v) for k, v in cfg["figures"].items()}
    cfg["geometry"]["lab_parameters"] = str(ROOT / "resources" / "extruder_lab.yaml")
    with pytest.raises(ConfigError) as info:
        validate(cfg, root=tmp_path)
    for text in expected:
        assert text in str(info.value), str(info.value)


def test_duplicate_case_names(tmp_path, default_config):
    (tmp_path / "config").mkdir()
    rows = "C\tpremix\tlow\t500\tx\nC\tpremix\tlow\t50\ty\n"
    (tmp_path / "config" / "cases.tsv").write_text(HEADER + rows)
    default_config["geometry"]["lab_parameters"] = str(ROOT / "resources" / "extruder_lab.yaml")
    with pytest.raises(ConfigError, match="duplicate case name 'C'"):
        validate(default_config, root=tmp_path)


def test_presets_are_valid():
    for overlay in ((), ("smoke.yaml",), ("paper.yaml",)):
        if overlay and not (ROOT / "config" / overlay[0]).exists():
            pytest.fail(f"preset {overlay[0]} missing")
        cases = validate(load_config(*overlay))
        assert [c["case"] for c in cases][:5] == ["A", "B", "C", "D", "E"]


def test_sweep_adds_cases(default_config):
    default_config["sweeps"] = [{"base": "C", "parameter": "rpm", "values": [100, 250]}]
    names = [c["case"] for c in validate(default_config)]
    assert names[-2:] == ["C_rpm100", "C_rpm250"]


def test_snakemake_reports_config_error_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("simulation:\n  rayleigh_fraction: 2.0\n")
    snakemake = shutil.which("snakemake", path=str(ROOT / ".venv" / "bin")) or "snakemake"
    proc = subprocess.run(
        [snakemake, "-n", "--cores", "1", "--configfile", str(bad)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode != 0
    output = proc.stdout + proc.stderr
    assert "simulation.rayleigh_fraction = 2.0: must be <= 1" in output
    assert "Traceback" not in output


# -- values that pass the schema but cannot finish or name the wrong key -------------

DERIVED_MISTAKES = {
    "segment longer than the run": (
        _set("simulation.segment_revolutions", 5.0),
        ["simulation.segment_revolutions = 5.0", "simulation.max_revolutions"],
    ),
    "steady-state window longer than the run": (
        _set("steady_state.window_segments", 50),
        ["steady_state.window_segments = 50", "simulation.max_revolutions", "never"],
    ),
}


@pytest.mark.parametrize("name", sorted(DERIVED_MISTAKES))
def test_derived_mistake_is_named(name, default_config):
    mutate, expected = DERIVED_MISTAKES[name]
    mutate(default_config)
    with pytest.raises(ConfigError) as info:
        validate(default_config)
    message = str(info.value)
    assert "\n" not in message
    for text in expected:
        assert text in message, message


def test_derived_check_names_the_key_the_user_changed(default_config):
    """Both diameters at 1 mm: the error leads with a diameter, not the section margin."""
    default_config["materials"]["AM"]["diameter"] = 1.0e-3
    default_config["materials"]["BC"]["diameter"] = 1.0e-3
    with pytest.raises(ConfigError) as info:
        validate(default_config)
    message = str(info.value)
    assert message.startswith("materials.AM.diameter = 0.001"), message
    assert "two AM diameters" in message, message


def test_derived_check_leads_with_the_changed_margin(default_config):
    default_config["section"]["end_margin_diameters"] = 20.0
    with pytest.raises(ConfigError) as info:
        validate(default_config)
    assert str(info.value).startswith("section.end_margin_diameters = 20.0"), str(info.value)


LAB = (ROOT / "resources" / "extruder_lab.yaml").read_text()

LAB_MISTAKES = {
    "negative length": (
        LAB.replace("pitch_tip: 0.008", "pitch_tip: -0.008"),
        ["pitch_tip", "-0.008"],
    ),
    "exponent as text": (
        LAB.replace("pitch_tip: 0.008", "pitch_tip: 8e-3"),  # YAML reads it as text
        ["pitch_tip", "1.0e+5"],
    ),
    "unknown key": (LAB + "srew_length: 0.1\n", ["unknown", "'srew_length'"]),
    "missing key": (LAB.replace("die_length: 0.006\n", ""), ["missing", "'die_length'"]),
    "flights leave no channel": (
        LAB.replace("flight_width_tip: 0.0008", "flight_width_tip: 0.007"),
        ["flight_width_tip", "no channel"],
    ),
    "not YAML": (LAB + "pitch_feed: [0.016\n", ["YAML"]),
    "not a mapping": ("- 0.11\n- 0.014\n", ["mapping"]),
}


@pytest.mark.parametrize("name", sorted(LAB_MISTAKES))
def test_lab_geometry_file_is_checked_with_the_config(name, tmp_path, default_config):
    text, expected = LAB_MISTAKES[name]
    lab = tmp_path / "lab.yaml"
    lab.write_text(text)
    default_config["geometry"]["lab_parameters"] = str(lab)
    with pytest.raises(ConfigError) as info:
        validate(default_config)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"geometry.lab_parameters = {str(lab)!r}"), message
    for part in expected:
        assert part in message, message


def test_missing_lab_geometry_file_is_named(default_config):
    default_config["geometry"]["lab_parameters"] = "resources/no_such_lab.yaml"
    with pytest.raises(ConfigError, match="geometry.lab_parameters = 'resources/no_such_lab.yaml'"):
        validate(default_config)


def test_bad_lab_file_stops_snakemake_before_any_job(tmp_path):
    """One line, no traceback, exit 1, and no results/ folder: the geometry job never starts."""
    lab = tmp_path / "lab.yaml"
    lab.write_text(LAB.replace("flank_angle_deg: 15.0", "flank_angle_deg: 50.0"))
    study = f"test_badlab_{tmp_path.name}"
    overlay = tmp_path / "bad.yaml"
    overlay.write_text(
        f"study:\n  name: {study}\n  preset: custom\n  seed: 1\n"
        f"geometry:\n  lab_parameters: {lab}\n"
    )
    snakemake = shutil.which("snakemake", path=str(ROOT / ".venv" / "bin")) or "snakemake"
    results = ROOT / "results" / study
    try:
        proc = subprocess.run(
            [snakemake, "--cores", "1", "--configfile", str(overlay)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
        )
        output = proc.stdout + proc.stderr
        assert proc.returncode == 1, output
        assert "Traceback" not in output, output
        errors = [line for line in output.splitlines() if "error" in line.lower()]
        assert errors == [
            f"Configuration error: geometry.lab_parameters = {str(lab)!r}: "
            "lab parameter flank_angle_deg = 50.0: must be in [0, 45)"
        ], output
        assert not results.exists()
    finally:
        shutil.rmtree(results, ignore_errors=True)


def test_impossible_material_stops_snakemake_before_any_job(tmp_path):
    """An AM stiffer than diamond in an overlay: one line naming key, value and range,
    exit 1, no traceback and no results/ folder (the contrast cap would have hidden it)."""
    study = f"test_badmaterial_{tmp_path.name}"
    overlay = tmp_path / "bad.yaml"
    overlay.write_text(
        f"study:\n  name: {study}\n  preset: custom\n  seed: 1\n"
        "materials:\n  AM:\n    youngs_modulus: 1.0e+30\n"
    )
    snakemake = shutil.which("snakemake", path=str(ROOT / ".venv" / "bin")) or "snakemake"
    results = ROOT / "results" / study
    try:
        proc = subprocess.run(
            [snakemake, "-n", "--cores", "1", "--configfile", str(overlay)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        output = proc.stdout + proc.stderr
        assert proc.returncode == 1, output
        assert "Traceback" not in output, output
        errors = [line for line in output.splitlines() if "error" in line.lower()]
        assert errors == [
            "Configuration error: materials.AM.youngs_modulus = 1e+30: must be in "
            "[1000, 1.2e+12] (Pa; from a soft gel's ~1e3 Pa to diamond's ~1.2e12 Pa, "
            "the stiffest solid)"
        ], output
        assert not results.exists()
    finally:
        shutil.rmtree(results, ignore_errors=True)


def test_a_sequential_case_whose_window_outlasts_the_run_is_warned_of(default_config):
    cases = validate(default_config)
    assert stop_window_warnings(default_config, cases) == []  # B: 20 segments of 40
    _set("feed.sequential_cycle_segments", 25)(default_config)
    (line,) = stop_window_warnings(default_config, validate(default_config))
    for text in ("case B", "50 segments", "feed.sequential_cycle_segments = 25", "max_revolutions"):
        assert text in line, line
