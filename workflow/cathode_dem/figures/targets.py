"""What the figures stage (rules/figures.smk) compares and produces, from config and case matrix."""

from __future__ import annotations

from collections.abc import Sequence

from cathode_dem.vocabulary import FIGURE_NAMES, MOVIES

#: The figure modules every figure rule imports (editing them reruns figures only).
SHARED_MODULES = ("style", "common")


def plot_code(package: str, style_file: str, *modules: str) -> list[str]:
    """The style file, the shared and the named modules of the figures package ``package``.

    The rules pass the paths of the workflow's own copy (under ``workflow.basedir``), so
    an edit to the code a figure is drawn with reruns that figure.
    """
    return [style_file, *(f"{package}/{m}.py" for m in (*SHARED_MODULES, *modules))]


def figure_case_lists(figures: dict, case_by_name: dict[str, dict]) -> dict[str, list[dict]]:
    """``{figure: [case entries]}`` of the figures that compare cases (``config["figures"]``).

    The names are those ``config.check_figures`` accepted: every one is in the case matrix.
    """
    return {
        figure: [case_by_name[name] for name in names]
        for figure, names in figures.items()
        if isinstance(names, list)
    }


def sweep_groups(cases: Sequence[dict]) -> dict[tuple[str, str], list[dict]]:
    """``{(base, parameter): [base case, swept cases...]}`` of the user-defined sweeps."""
    by_name = {c["case"]: c for c in cases}
    out: dict[tuple[str, str], list[dict]] = {}
    for case in cases:
        sweep = case.get("sweep")
        if sweep:
            key = (sweep["base"], sweep["parameter"])
            out.setdefault(key, [by_name[sweep["base"]]]).append(case)
    return out


def figure_targets(
    results: str,
    case_names: Sequence[str],
    sweeps: dict[tuple[str, str], list[dict]],
    movies: bool,
) -> list[str]:
    """All figures (PDF and PNG), sweep trends, summary tables and, if ``movies``, the GIFs."""
    names = [*FIGURE_NAMES, *(f"sweep_{b}_{p}" for b, p in sweeps)]
    targets = [f"{results}/figures/{n}.{ext}" for n in names for ext in ("pdf", "png")]
    targets += [f"{results}/tables/{t}" for t in ("properties.md", "properties.tex", "runs.md")]
    if movies:
        targets += [f"{results}/movies/{c}_{m}.gif" for c in case_names for m in MOVIES]
    return targets
