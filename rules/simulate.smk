from cathode_dem.runplan import estimate_cost
from cathode_dem.io import read_json


rule deck:
    """The run plan and LIGGGHTS deck of one case."""
    input:
        geometry=f"{RESULTS}/geometry/geometry.json",
    output:
        plan=f"{RESULTS}/sim/{{case}}/plan.json",
        deck=f"{RESULTS}/sim/{{case}}/deck.liggghts",
    params:
        case=lambda wc: CASE_BY_NAME[wc.case],
        config=lambda wc: {k: v for k, v in config.items() if k not in ("figures", "properties")},
    log:
        f"{LOGS}/deck/{{case}}.log",
    script:
        "../workflow/scripts/deck.py"


def _cost(input, attempt):
    return estimate_cost(read_json(input.plan))


rule simulate:
    """Run LIGGGHTS in restartable segments until the outlet is steady (or the time limit)."""
    input:
        plan=rules.deck.output.plan,
        deck=rules.deck.output.deck,
        geometry=rules.geometry.output.geometry,
    output:
        run=f"{RESULTS}/sim/{{case}}/run.json",
        snapshots=f"{RESULTS}/sim/{{case}}/snapshots.h5",
        vtk=directory(f"{RESULTS}/sim/{{case}}/vtk"),
    params:
        # Restart files live here, outside the declared outputs, so they survive
        # Snakemake's removal of incomplete outputs and a rerun resumes from them.
        workdir=lambda wc: f"{RESULTS}/sim/{wc.case}/work",
        preset=config["study"]["preset"],
    threads: config["simulation"]["mpi_ranks"]
    resources:
        tasks=config["simulation"]["mpi_ranks"],
        mpi="mpirun",
        runtime=lambda wc, input, attempt: _cost(input, attempt)["runtime_minutes"] * attempt,
        mem_mb=lambda wc, input, attempt: _cost(input, attempt)["mem_mb"] * attempt,
    log:
        f"{LOGS}/simulate/{{case}}.log",
    benchmark:
        f"{BENCH}/simulate/{{case}}.tsv"
    script:
        "../workflow/scripts/simulate.py"
