"""docs/model.md agrees with the configs and the code, and the docs' links resolve.

The model description states values that live in config/ and workflow/cathode_dem; this
reads them from both and fails where they differ. Tables whose header is
``| key | default | smoke | paper |`` name a config key per row and are checked row by
row against the three presets as Snakemake sees them. No LIGGGHTS, no snakemake.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
import yaml
from cathode_dem import config as config_mod
from cathode_dem.simulate import materials
from cathode_dem.simulate.cost import RATE_BY_DIVISOR

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
MODEL = DOCS / "model.md"
PRESETS = ("default", "smoke", "paper")

#: The top-level sections other files link to, in this order.
SECTIONS = (
    "Glossary",
    "Materials and formulation",
    "Contact model",
    "Cohesion sets",
    "Time step and reductions",
    "Extruder",
    "Feeding",
    "Start and stop",
    "Section and properties",
    "The reduction check",
    "Cost",
    "What the presets can and cannot show",
)
MAX_LINES = 550
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")
#: A divisor written as a modulus over a number ("E/1e6", "E / 1000"): the letter E is
#: case E's; the divisor is written "D = 1e6" or "moduli / 1e6".
MODULUS_OVER = re.compile(r"\bE\s*/\s*\d")


def doc_files() -> list[Path]:
    return [MODEL, DOCS / "glossary.md", *sorted((DOCS / "notes").glob("*.md"))]


@pytest.fixture(scope="module")
def model_text() -> str:
    return MODEL.read_text()


@pytest.fixture(scope="module")
def presets() -> dict[str, dict]:
    return config_mod.preset_configs(ROOT)


def section(text: str, title: str) -> str:
    """The body of the top-level section ``## title`` (up to the next ``## ``)."""
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert match, f"docs/model.md has no section '## {title}'"
    return match.group(1)


def table_rows(text: str, header: tuple[str, ...]) -> list[list[str]]:
    """The body rows of every Markdown table in ``text`` whose header cells are ``header``."""
    rows, inside = [], False
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped.startswith("|"):
            inside = False
            continue
        cells = [c.strip() for c in stripped.strip("|").split("|")]
        if tuple(cells) == header:
            inside = True
        elif inside and not set(stripped) <= set("|-: "):
            rows.append(cells)
    return rows


def number(text: str) -> float:
    """The leading number of a cell: '10 um' -> 10.0, '1.4e6' -> 1.4e6, '2.88e4' -> 28800."""
    match = re.match(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text.replace(" ", "", 1).strip())
    assert match, f"no number in {text!r}"
    return float(match.group(0))


def cell_value(cell: str):
    """A table cell as a config value: numbers, none, [lists] and bare words."""
    cell = cell.strip("`").strip()
    if cell.startswith("["):
        return [cell_value(item) for item in cell.strip("[]").split(",") if item.strip()]
    try:
        return float(cell)
    except ValueError:
        return cell


def same(documented, configured) -> bool:
    if documented == "none":  # YAML null, or the word itself (feed.prefill.region)
        return configured in (None, "none")
    if isinstance(documented, list):
        return (
            isinstance(configured, list)
            and len(documented) == len(configured)
            and all(same(d, c) for d, c in zip(documented, configured, strict=True))
        )
    if isinstance(documented, float):
        return isinstance(configured, (int, float)) and math.isclose(
            documented, configured, rel_tol=1e-9
        )
    return documented == configured


def test_sections(model_text):
    titles = tuple(re.findall(r"^## (.+)$", model_text, re.M))
    assert titles == SECTIONS


def test_preset_tables_agree_with_config(model_text, presets):
    rows = table_rows(model_text, ("key", *PRESETS))
    keys = [row[0].strip("`") for row in rows]
    # the values the issue names are among the rows
    for key in (
        "reductions.stiffness_divisor",
        "simulation.max_revolutions",
        "geometry.keep_length_fraction",
        "feed.mode",
        "steady_state.window_segments",
    ):
        assert key in keys, f"docs/model.md has no preset-table row for {key}"
    wrong = []
    for row in rows:
        key = row[0].strip("`")
        for preset, cell in zip(PRESETS, row[1:], strict=True):
            configured = config_mod.get_key(presets[preset], key)
            if not same(cell_value(cell), configured):
                wrong.append(f"{key} ({preset}): docs {cell!r}, config {configured!r}")
    assert not wrong, "docs/model.md disagrees with config:\n" + "\n".join(wrong)


def test_stiffness_divisor_in_text(model_text, presets):
    # default and smoke at D = 1e6, the paper preset (the study's) at D = 1e3
    assert presets["default"]["reductions"]["stiffness_divisor"] == 1.0e6
    assert presets["paper"]["reductions"]["stiffness_divisor"] == 1.0e3
    glossary = (DOCS / "glossary.md").read_text()
    for preset, value in (("default", "1e6"), ("paper", "1e3")):
        divisor = presets[preset]["reductions"]["stiffness_divisor"]
        assert float(value) == divisor
        assert f"D = {value}" in glossary
        assert f"D = {value}" in model_text


def test_particle_types(model_text, presets):
    mats = presets["default"]["materials"]
    header = (
        "type",
        "diameter",
        "density",
        "Young's modulus (physical)",
        "Poisson ratio",
        "source",
    )
    rows = {
        row[0]: row for row in table_rows(section(model_text, "Materials and formulation"), header)
    }
    assert set(rows) == {"AM", "BC", "wall"}
    for name in ("AM", "BC"):
        assert number(rows[name][1]) * 1e-6 == pytest.approx(mats[name]["diameter"])
        assert number(rows[name][4]) == pytest.approx(mats[name]["poisson_ratio"])
    for name in ("AM", "BC", "wall"):
        assert number(rows[name][3]) * 1e9 == pytest.approx(mats[name]["youngs_modulus"])
    comps = presets["default"]["formulation"]["components"]
    assert number(rows["AM"][2]) == pytest.approx(comps["LFP"]["density"])


def test_formulation(model_text, presets):
    text = section(model_text, "Materials and formulation")
    comps = presets["default"]["formulation"]["components"]
    rows = table_rows(text, ("component", "mass fraction", "density (kg/m3)"))
    documented = {row[0].split()[0]: (number(row[1]), number(row[2])) for row in rows}
    assert documented == {
        name: (pytest.approx(c["mass_fraction"]), pytest.approx(c["density"]))
        for name, c in comps.items()
    }
    formulation = materials.config_formulation(presets["default"])
    phi = re.search(r"AM volume fraction (\d\.\d+)", text).group(1)
    assert float(phi) == pytest.approx(formulation.am_volume_fraction, abs=5e-4)


def test_cohesion_sets(model_text, presets):
    rows = table_rows(
        section(model_text, "Cohesion sets"),
        (
            "set",
            "AM-BC",
            "BC-BC",
            "BC-wall",
            "strength / weight",
            "resting overlap / R*, BC-BC (AM-BC)",
        ),
    )
    assert [row[0] for row in rows] == ["low", "high"]
    for row in rows:
        ced = presets["default"]["cohesion"][row[0]]
        assert [number(c) for c in row[1:4]] == [
            pytest.approx(ced[p]) for p in ("AM-BC", "BC-BC", "BC-wall")
        ]


def test_contact_parameters(model_text, presets):
    rows = table_rows(
        section(model_text, "Contact model"),
        ("pair", "restitution", "friction", "rolling friction"),
    )
    contact = presets["default"]["contact"]
    assert len(rows) == 5
    for pair, *values in rows:
        assert [float(v) for v in values] == [
            contact[k][pair] for k in ("restitution", "friction", "rolling_friction")
        ]


def test_throughput_the_prediction_assumes(model_text):
    text = section(model_text, "Cost")
    rate = re.compile(r"(\d\.\d+e\d+)\s+(?:particle-steps per second|per core)")
    stated = {float(v) for v in rate.findall(text)}
    assert stated == set(RATE_BY_DIVISOR.values())


def test_rule_all_and_speed_cases(model_text, presets):
    assert presets["default"]["study"]["speed_cases"] == ["E"]
    text = section(model_text, "Cost")
    assert "rule all runs cases A-D" in text
    assert "`study.speed_cases: [E]`" in text
    assert presets["smoke"]["study"]["speed_cases"] == []
    assert presets["paper"]["study"]["speed_cases"] == []


def test_no_dates_and_length(model_text):
    # note file names carry their date; the text itself carries none
    text = LINK.sub("", model_text)
    assert not DATE.findall(text), "docs/model.md describes the model as it is, without dates"
    assert len(model_text.splitlines()) <= MAX_LINES


@pytest.mark.parametrize("path", doc_files(), ids=lambda p: p.name)
def test_no_modulus_over_number(path):
    found = MODULUS_OVER.findall(path.read_text())
    assert not found, f"{path.name}: write 'D = 1e6' or 'moduli / 1e6', not {found[0]!r}..."


def slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    return {slug(h) for h in re.findall(r"^#+ (.+)$", path.read_text(), re.M)}


@pytest.mark.parametrize("path", doc_files(), ids=lambda p: p.name)
def test_relative_links_resolve(path):
    broken = []
    for target in LINK.findall(path.read_text()):
        if re.match(r"[a-z]+:", target):
            continue  # http(s), mailto
        file_part, _, anchor = target.partition("#")
        resolved = (path.parent / file_part).resolve() if file_part else path
        missing_anchor = bool(anchor) and resolved.suffix == ".md" and resolved.exists()
        if not resolved.exists() or (missing_anchor and anchor not in anchors(resolved)):
            broken.append(target)
    assert not broken, f"{path.relative_to(ROOT)}: links to nothing: {broken}"


def test_notes_index_lists_every_note():
    index = (DOCS / "notes" / "README.md").read_text()
    notes = sorted(p.name for p in (DOCS / "notes").glob("20*.md"))
    listed = re.findall(r"\]\((20[^)]+\.md)\)", index)
    assert sorted(listed) == notes
    dates = [name[:10] for name in listed]
    assert dates == sorted(dates, reverse=True), "the index lists the newest note first"


def test_cell_value_reads_config_forms():
    assert cell_value("1e6") == 1.0e6
    assert same(cell_value("none"), None)
    assert not same(cell_value("none"), 0.0)
    assert cell_value("[4, 6, 8]") == [4.0, 6.0, 8.0]
    assert same(cell_value("[E]"), ["E"])
    assert not same(cell_value("1e3"), yaml.safe_load("1.0e+6"))


def grouped_numbers(text: str) -> list[float]:
    """Numbers written with a space between thousands ('61 949', '1985', '2.06')."""
    found = re.findall(r"\d{1,3}(?: \d{3})+(?!\d)|\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)
    return [float(n.replace(" ", "")) for n in found]


def test_predicted_cost_table(model_text, presets):
    """The Cost section's predicted figures are what the prediction gives today."""
    from cathode_dem import budget
    from cathode_dem.cases.table import read_cases

    rows = table_rows(
        section(model_text, "Cost"),
        (
            "preset",
            "particles per case (extruder, feed layer, tube)",
            "steps, A-D / E",
            "predicted per case, A-D / E",
            "predicted target time",
        ),
    )
    assert [row[0] for row in rows] == list(PRESETS)
    for name, particles, steps, per_case, _target in rows:
        cfg = presets[name]
        predictions = {
            p["case"]: p for p in budget.predict(cfg, read_cases(ROOT / cfg["cases"], cfg))
        }
        a, e = predictions["A"], predictions["E"]
        parts = [a["particles_by_part"][k] for k in ("extruder", "feed_layer", "filament")]
        assert grouped_numbers(particles) == [round(a["particles"]), *map(round, parts)], name
        assert grouped_numbers(steps) == [
            pytest.approx(a["steps"], rel=0.01),
            pytest.approx(e["steps"], rel=0.01),
        ], name
        hours = [h / 60 if "min" in per_case else h for h in grouped_numbers(per_case)[:2]]
        assert hours[0] == pytest.approx(a["hours"], rel=0.05), name
        assert hours[1] == pytest.approx(e["hours"], rel=0.05), name
    default = presets["default"]
    predictions = budget.predict(default, read_cases(ROOT / default["cases"], default))
    rule_all = re.search(r"rule all \(A-D\): (\d+(?:\.\d+)?) h on 2 cores", model_text)
    assert float(rule_all.group(1)) == pytest.approx(
        budget.target_hours(predictions, list("ABCD"), 2), abs=0.05
    )


def test_group_table(model_text):
    """The dimensionless groups per preset are the table group_table prints from the configs."""
    from cathode_dem.simulate.group_table import group_table

    printed = [line for line in group_table(ROOT).splitlines() if line.startswith("|")]
    documented = section(model_text, "Time step and reductions").splitlines()
    start = documented.index(printed[0])
    assert documented[start : start + len(printed)] == printed


def test_cluster_allocation_table_is_the_model_s():
    """docs/cluster.md's table by allocation is what bench/allocation.py prints from the
    configs and the cost model as they stand."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("allocation", ROOT / "bench" / "allocation.py")
    allocation = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(allocation)
    table = allocation.markdown(allocation.allocation_rows())
    text = " ".join((DOCS / "cluster.md").read_text().split())
    for row in table.splitlines():
        assert " ".join(row.split()) in text, row
