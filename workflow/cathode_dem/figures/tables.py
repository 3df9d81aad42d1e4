"""Summary tables: electrode properties of all cases (Markdown, LaTeX) and run metadata (HTML).

Numbers keep three significant digits; units are in the column headers (SI).
"""

from __future__ import annotations

import csv
import html
import os
from collections.abc import Sequence

from cathode_dem.io import read_json, write_text

PathLike = str | os.PathLike[str]

#: Column of properties.tsv -> header (with unit), in table order; others follow as named.
PROPERTY_HEADERS = {
    "porosity": "Porosity (–)",
    "porosity_percolating": "Percolating porosity (–)",
    "porosity_exact": "Porosity, exact (–)",
    "porosity_exact_stderr": "Porosity, exact, std. err. (–)",
    "electrical_conductivity": "σ (S/m)",
    "effective_diffusivity": "D_eff/D_0 (–)",
    "tortuosity_factor": "Tortuosity factor (–)",
    "tortuosity_factor_percolating": "Tortuosity factor, percolating (–)",
    "macmullin_number": "MacMullin number (–)",
    "bc_coordination_number": "BC-BC coordination (–)",
    "n_particles": "Particles",
    "voxel_size": "Voxel size (m)",
}
LATEX_HEADERS = {
    "porosity": r"$\varepsilon$",
    "porosity_percolating": r"$\varepsilon_\mathrm{perc}$",
    "porosity_exact": r"$\varepsilon_\mathrm{exact}$",
    "porosity_exact_stderr": r"$\sigma(\varepsilon_\mathrm{exact})$",
    "electrical_conductivity": r"$\sigma_\mathrm{el}$ (S\,m$^{-1}$)",
    "effective_diffusivity": r"$D_\mathrm{eff}/D_0$",
    "tortuosity_factor": r"$\tau$",
    "tortuosity_factor_percolating": r"$\tau_\mathrm{perc}$",
    "macmullin_number": r"$N_\mathrm{M}$",
    "bc_coordination_number": r"$Z_\mathrm{BC\text{-}BC}$",
    "n_particles": r"$N$",
    "voxel_size": r"voxel (m)",
}


def fmt(value) -> str:
    """A table cell: three significant digits for numbers, '–' for empty."""
    if value is None or value == "":
        return "–"
    if isinstance(value, bool):
        return str(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if number.is_integer() and abs(number) < 1e6:
        return str(int(number))
    return f"{number:.3g}"


def read_tsv(path: PathLike) -> list[dict]:
    """Rows of a TSV file as dicts."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


def _markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r.replace("|", "\\|") for r in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _latex_escape(text: str) -> str:
    for a, b in (
        ("\\", r"\textbackslash{}"),
        ("&", r"\&"),
        ("%", r"\%"),
        ("_", r"\_"),
        ("#", r"\#"),
        ("$", r"\$"),
        ("{", r"\{"),
        ("}", r"\}"),
    ):
        text = text.replace(a, b)
    return text


def write_properties_tables(
    tsv: PathLike,
    cases: Sequence[dict],
    markdown: PathLike,
    latex: PathLike,
    html_path: PathLike | None = None,
) -> None:
    """The property table of all cases as Markdown, a LaTeX booktabs tabular and HTML."""
    rows = read_tsv(tsv)
    descriptions = {c["case"]: c.get("description", "") for c in cases}
    columns = [k for k in PROPERTY_HEADERS if rows and k in rows[0]]
    columns += [k for k in (rows[0] if rows else {}) if k not in columns and k != "case"]
    md_rows = [
        [r["case"], descriptions.get(r["case"], ""), *(fmt(r.get(k)) for k in columns)]
        for r in rows
    ]
    header = ["Case", "Description", *(PROPERTY_HEADERS.get(k, k) for k in columns)]
    write_text(markdown, _markdown(header, md_rows))
    if html_path is not None:
        write_text(html_path, _html_page("Electrode properties", [_html_table(header, md_rows)]))
    tex = [
        "% Electrode properties of the filament section per case (generated; SI units).",
        r"\begin{tabular}{l" + "r" * len(columns) + "}",
        r"\toprule",
        " & ".join(["Case", *(LATEX_HEADERS.get(k, _latex_escape(k)) for k in columns)]) + r" \\",
        r"\midrule",
    ]
    tex += [
        " & ".join([_latex_escape(r["case"]), *(fmt(r.get(k)) for k in columns)]).replace("–", "--")
        + r" \\"
        for r in rows
    ]
    tex += [r"\bottomrule", r"\end{tabular}", ""]
    write_text(latex, "\n".join(tex))


#: Run metadata columns: (header, function of run.json).
RUN_COLUMNS = (
    ("Preset", lambda r: r.get("preset")),
    ("Feeding", lambda r: r.get("feeding")),
    ("Cohesion", lambda r: r.get("cohesion")),
    ("Screw speed (rpm)", lambda r: r.get("rpm")),
    ("Stop reason", lambda r: r.get("stop_reason")),
    ("Simulated time (s)", lambda r: r.get("simulated_time")),
    ("Wall time (s)", lambda r: r.get("wall_time")),
    ("Time step (s)", lambda r: r.get("time_step")),
    ("Δt / t_Rayleigh (–)", lambda r: r.get("time_step_over_rayleigh_time")),
    ("AM prefilled", lambda r: _get(r, "particles", "prefilled", "AM")),
    ("BC prefilled", lambda r: _get(r, "particles", "prefilled", "BC")),
    ("AM fed", lambda r: _get(r, "particles", "fed", "AM")),
    ("BC fed", lambda r: _get(r, "particles", "fed", "BC")),
    ("AM out", lambda r: _get(r, "particles", "out", "AM")),
    ("BC out", lambda r: _get(r, "particles", "out", "BC")),
    ("Inside", lambda r: _get(r, "particles", "inside")),
    ("Lost", lambda r: _get(r, "particles", "lost")),
    ("AM vol. fraction fed (–)", lambda r: r.get("fed_am_volume_fraction")),
    ("AM vol. fraction out (–)", lambda r: r.get("outlet_am_volume_fraction")),
    ("Particle steps per s", lambda r: r.get("particle_steps_per_second")),
    ("Stiffness divisor", lambda r: _get(r, "reductions", "stiffness_divisor")),
    ("Density factor", lambda r: _get(r, "reductions", "density_factor")),
)


def _get(record: dict, *keys):
    for key in keys:
        if not isinstance(record, dict) or key not in record:
            return None
        record = record[key]
    return record


def flatten(data, prefix: str = "") -> dict[str, object]:
    """Nested dicts to ``{"a / b / c": scalar}`` (lists are left out)."""
    out: dict[str, object] = {}
    if isinstance(data, dict):
        for key, value in data.items():
            out.update(flatten(value, f"{prefix} / {key}" if prefix else str(key)))
    elif not isinstance(data, list):
        out[prefix] = data
    return out


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _html_page(title: str, body: Sequence[str]) -> str:
    style = (
        "body{font-family:sans-serif;font-size:13px}table{border-collapse:collapse;margin:8px 0}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}"
        "td:first-child,td:nth-child(2){text-align:left}"
    )
    head = f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
    return "\n".join([head, f"<style>{style}</style></head><body>", *body, "</body></html>"]) + "\n"


def write_run_summary(
    runs: Sequence[PathLike],
    cases: Sequence[dict],
    study: dict,
    tsv: PathLike,
    markdown: PathLike,
    html_path: PathLike,
) -> None:
    """Run metadata of every case (TSV, Markdown) and an HTML page with the reductions."""
    records = [read_json(p) for p in runs]
    names = [c["case"] for c in cases]
    header = ["Case", *(h for h, _ in RUN_COLUMNS)]
    rows = [
        [n, *(fmt(get(r)) for _, get in RUN_COLUMNS)] for n, r in zip(names, records, strict=True)
    ]
    write_text(tsv, "\n".join("\t".join(row) for row in [header, *rows]) + "\n")
    write_text(markdown, _markdown(header, rows))
    reductions = [
        flatten({k: v for k, v in (r.get("reductions") or {}).items() if k != "notes"})
        for r in records
    ]
    keys = list(dict.fromkeys(k for red in reductions for k in red))
    red_rows = [[k, *(fmt(red.get(k)) for red in reductions)] for k in keys]
    notes = sorted({str((r.get("reductions") or {}).get("notes", "")) for r in records} - {""})
    body = [
        f"<h2>Study {html.escape(str(study.get('name', '')))}, preset "
        f"{html.escape(str(study.get('preset', '')))}</h2>",
        f"<p>{html.escape(str(study.get('description', '')))}</p>",
        "<h3>Runs</h3>",
        _html_table(header, rows),
        "<h3>Reductions against the physical system and the dimensionless groups they change</h3>",
        _html_table(["Quantity", *names], red_rows),
        *(f"<p>{html.escape(n)}</p>" for n in notes),
    ]
    write_text(html_path, _html_page("Run metadata", body))
