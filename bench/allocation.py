"""The paper preset's predicted cost by allocation: per case and for the whole study at
16, 32, 64 and 128 ranks per case, from the same model ``snakemake -n`` prints and the
SLURM requests use (``budget.predict``, ``simulate.cost``), beside the ceiling the static
``processors`` grid's measured imbalance puts on each count. Predicted, not measured.

    .venv/bin/python bench/allocation.py      # prints the table of docs/cluster.md
"""

from __future__ import annotations

import argparse

from cathode_dem.cases.table import read_cases
from cathode_dem.config import ROOT, deep_merge, preset_configs
from cathode_dem.simulate.cost import imbalance, speedup

RANKS = (16, 32, 64, 128)


def allocation_rows(ranks: tuple[int, ...] = RANKS) -> list[dict]:
    """Per rank count: each case's predicted days, the study's (every case at once) and its
    core-hours, the model's speed-up and the imbalance's ceiling on it."""
    from cathode_dem import budget

    paper = preset_configs(ROOT)["paper"]
    rows = []
    for n in ranks:
        config = deep_merge(paper, {"simulation": {"mpi_ranks": n}})
        preds = budget.predict(config, read_cases(ROOT / config["cases"], config))
        days = {p["case"]: p["hours"] / 24.0 for p in preds}
        rows.append(
            {
                "ranks": n,
                "days": days,
                "study_days": max(days.values()),
                "study_ranks": n * len(preds),
                "core_hours": sum(p["hours"] * p["mpi_ranks"] for p in preds),
                "speedup": speedup(n, preds[0]["particles"]),
                "ceiling": n / imbalance(n),
            }
        )
    return rows


def markdown(rows: list[dict]) -> str:
    cases = list(rows[0]["days"])
    head = (
        "| ranks per case | "
        + " | ".join(f"case {c}" for c in cases)
        + " | whole study (every case at once) | core-hours | speed-up assumed | "
        "ceiling from the imbalance |"
    )
    lines = [head, "|" + "---|" * (len(cases) + 5)]
    for r in rows:
        lines.append(
            f"| {r['ranks']} | "
            + " | ".join(f"{r['days'][c]:.0f} d" for c in cases)
            + f" | {r['study_days']:.0f} d on {r['study_ranks']} ranks | "
            f"{r['core_hours']:.3g} | {r['speedup']:.1f} | {r['ceiling']:.1f} |"
        )
    return "\n".join(lines)


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    print(markdown(allocation_rows()))


if __name__ == "__main__":
    main()
