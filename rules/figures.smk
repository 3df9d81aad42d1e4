# The study's figures, summary tables, supporting movies and the report.
#
# Which cases each figure compares comes from config["figures"]; an empty list
# renders a placeholder figure that says so (the targets of rule all
# stay the same for every config). The code a figure is drawn with (its module,
# the figure modules that imports and the style file) is an input of its rule, so
# editing it reruns the figures drawn with it, never simulations.


report: "../report/workflow.rst"


from cathode_dem import verdicts
from cathode_dem.figures import targets as figure_targets

FIGURES = f"{RESULTS}/figures"
# the workflow's own figure code and style file: the code inputs of each figure rule
FIGURE_CODE = f"{workflow.basedir}/workflow/cathode_dem/figures"
PLOT_STYLE = f"{workflow.basedir}/resources/plot_style.mplstyle"
plot_code = lambda module: figure_targets.plot_code(FIGURE_CODE, PLOT_STYLE, module)
FIG_CASES = figure_targets.figure_case_lists(config["figures"], CASE_BY_NAME)
SWEEPS = figure_targets.sweep_groups(CASES)
# the preset and its reductions under every figure; under a figure comparing cases, the
# comparison check's recorded verdict at this divisor (config/comparison_verdicts.yaml)
VERDICTS = verdicts.load()
footnote = lambda figure: figure_targets.figure_footnote(
    config["study"], config["reductions"], FIG_CASES.get(figure, ()), VERDICTS
)
# The figure, movie and table targets of rule all, and of rule speed (study.speed_cases).
FIGURE_TARGETS = figure_targets.figure_targets(
    RESULTS, TARGETS["all"], SWEEPS, config["figures"]["movies"], tables=True
)
SPEED_FIGURE_TARGETS = figure_targets.figure_targets(
    RESULTS, TARGETS["speed"], SWEEPS, config["figures"]["movies"], tables=False
)


rule fig2_geometry:
    """Fig. 2: the particles and the extruder (barrel, screws, inlets, outlet, filament)."""
    input:
        geometry=rules.geometry.output.geometry,
        code=plot_code("fig2_geometry"),
    output:
        pdf=f"{FIGURES}/fig2_geometry.pdf",
        png=report(
            f"{FIGURES}/fig2_geometry.png",
            caption="../report/fig2_geometry.rst",
            category="Figures",
            labels={"figure": "Fig. 2", "shows": "geometry"},
        ),
    log:
        f"{LOGS}/figures/fig2_geometry.log",
    benchmark:
        f"{BENCH}/figures/fig2_geometry.tsv"
    conda:
        ENV
    resources:
        mem_mb=2000,
    params:
        footnote=footnote("fig2_geometry"),
        am_diameter=config["materials"]["AM"]["diameter"],
        bc_diameter=config["materials"]["BC"]["diameter"],
    script:
        "../workflow/scripts/fig2_geometry.py"


rule fig3_mixing:
    """Fig. 3: mixing state (3D, by type) and partial RDFs of the feeding cases."""
    input:
        snapshots=[
            f"{RESULTS}/sim/{c['case']}/snapshots.h5" for c in FIG_CASES["fig3_mixing"]
        ],
        structures=[
            f"{RESULTS}/structure/{c['case']}.json" for c in FIG_CASES["fig3_mixing"]
        ],
        geometry=rules.geometry.output.geometry,
        code=plot_code("fig3_mixing"),
    output:
        pdf=f"{FIGURES}/fig3_mixing.pdf",
        png=report(
            f"{FIGURES}/fig3_mixing.png",
            caption="../report/fig3_mixing.rst",
            category="Figures",
            labels={"figure": "Fig. 3", "shows": "mixing"},
        ),
    log:
        f"{LOGS}/figures/fig3_mixing.log",
    benchmark:
        f"{BENCH}/figures/fig3_mixing.tsv"
    conda:
        ENV
    resources:
        mem_mb=4000,
    params:
        footnote=footnote("fig3_mixing"),
        cases=FIG_CASES["fig3_mixing"],
    script:
        "../workflow/scripts/fig3_mixing.py"


rule fig4_filling:
    """Fig. 4: evolution of the extruder filling, 3D views and fill curves."""
    input:
        snapshots=[
            f"{RESULTS}/sim/{c['case']}/snapshots.h5"
            for c in FIG_CASES["fig4_filling"]
        ],
        structures=[
            f"{RESULTS}/structure/{c['case']}.json" for c in FIG_CASES["fig4_filling"]
        ],
        geometry=rules.geometry.output.geometry,
        code=plot_code("fig4_filling"),
    output:
        pdf=f"{FIGURES}/fig4_filling.pdf",
        png=report(
            f"{FIGURES}/fig4_filling.png",
            caption="../report/fig4_filling.rst",
            category="Figures",
            labels={"figure": "Fig. 4", "shows": "filling"},
        ),
    log:
        f"{LOGS}/figures/fig4_filling.log",
    benchmark:
        f"{BENCH}/figures/fig4_filling.tsv"
    conda:
        ENV
    resources:
        mem_mb=4000,
    params:
        footnote=footnote("fig4_filling"),
        cases=FIG_CASES["fig4_filling"],
        all_names=CASE_NAMES,
    script:
        "../workflow/scripts/fig4_filling.py"


rule fig5_cohesion:
    """Fig. 5: filament microstructures and electrode properties, cohesion comparison."""
    input:
        sections=[
            f"{RESULTS}/section/{c['case']}.h5" for c in FIG_CASES["fig5_cohesion"]
        ],
        properties=[
            f"{RESULTS}/properties/{c['case']}.json"
            for c in FIG_CASES["fig5_cohesion"]
        ],
        code=plot_code("microstructure"),
    output:
        pdf=f"{FIGURES}/fig5_cohesion.pdf",
        png=report(
            f"{FIGURES}/fig5_cohesion.png",
            caption="../report/fig5_cohesion.rst",
            category="Figures",
            labels={"figure": "Fig. 5", "shows": "microstructure, cohesion"},
        ),
    log:
        f"{LOGS}/figures/fig5_cohesion.log",
    benchmark:
        f"{BENCH}/figures/fig5_cohesion.tsv"
    conda:
        ENV
    resources:
        mem_mb=2000,
    params:
        footnote=footnote("fig5_cohesion"),
        cases=FIG_CASES["fig5_cohesion"],
        all_names=CASE_NAMES,
        title="Fig. 5: cohesion",
    script:
        "../workflow/scripts/fig_microstructure.py"


use rule fig5_cohesion as fig6_speed with:
    input:
        sections=[f"{RESULTS}/section/{c['case']}.h5" for c in FIG_CASES["fig6_speed"]],
        properties=[
            f"{RESULTS}/properties/{c['case']}.json" for c in FIG_CASES["fig6_speed"]
        ],
        code=plot_code("microstructure"),
    output:
        pdf=f"{FIGURES}/fig6_speed.pdf",
        png=report(
            f"{FIGURES}/fig6_speed.png",
            caption="../report/fig6_speed.rst",
            category="Figures",
            labels={"figure": "Fig. 6", "shows": "microstructure, screw speed"},
        ),
    log:
        f"{LOGS}/figures/fig6_speed.log",
    benchmark:
        f"{BENCH}/figures/fig6_speed.tsv"
    params:
        footnote=footnote("fig6_speed"),
        cases=FIG_CASES["fig6_speed"],
        all_names=CASE_NAMES,
        title="Fig. 6: screw speed",


rule fig7_coordination:
    """Fig. 7: BC-BC coordination number distributions."""
    input:
        properties=[
            f"{RESULTS}/properties/{c['case']}.json"
            for c in FIG_CASES["fig7_coordination"]
        ],
        code=plot_code("fig7_coordination"),
    output:
        pdf=f"{FIGURES}/fig7_coordination.pdf",
        png=report(
            f"{FIGURES}/fig7_coordination.png",
            caption="../report/fig7_coordination.rst",
            category="Figures",
            labels={"figure": "Fig. 7", "shows": "BC-BC coordination"},
        ),
    log:
        f"{LOGS}/figures/fig7_coordination.log",
    benchmark:
        f"{BENCH}/figures/fig7_coordination.tsv"
    conda:
        ENV
    params:
        footnote=footnote("fig7_coordination"),
        cases=FIG_CASES["fig7_coordination"],
        all_names=CASE_NAMES,
    script:
        "../workflow/scripts/fig7_coordination.py"


rule sweep_trend:
    """Trend of every electrode property against the parameter of a user-defined sweep."""
    input:
        properties=lambda wc: [
            f"{RESULTS}/properties/{c['case']}.json"
            for c in SWEEPS[(wc.base, wc.parameter)]
        ],
        code=plot_code("sweep"),
    output:
        pdf=f"{FIGURES}/sweep_{{base}}_{{parameter}}.pdf",
        png=report(
            f"{FIGURES}/sweep_{{base}}_{{parameter}}.png",
            caption="../report/sweep.rst",
            category="Sweeps",
            labels={"base case": "{base}", "parameter": "{parameter}"},
        ),
    log:
        f"{LOGS}/figures/sweep_{{base}}_{{parameter}}.log",
    benchmark:
        f"{BENCH}/figures/sweep_{{base}}_{{parameter}}.tsv"
    wildcard_constraints:
        base="|".join(sorted({b for b, _ in SWEEPS})) or "(?!x)x",
        parameter="|".join(sorted({p for _, p in SWEEPS})) or "(?!x)x",
    conda:
        ENV
    params:
        footnote=footnote("sweep_trend"),
        cases=lambda wc: SWEEPS[(wc.base, wc.parameter)],
    script:
        "../workflow/scripts/fig_sweep.py"


rule properties_summary:
    """All electrode properties of all cases as Markdown, LaTeX and HTML tables."""
    input:
        table=rules.properties_table.output.table,
        code=plot_code("tables"),
    output:
        markdown=f"{RESULTS}/tables/properties.md",
        latex=f"{RESULTS}/tables/properties.tex",
        html=report(
            f"{RESULTS}/tables/properties.html",
            caption="../report/properties_table.rst",
            category="Tables",
            labels={"table": "electrode properties"},
        ),
    log:
        f"{LOGS}/figures/properties_summary.log",
    conda:
        ENV
    params:
        cases=ALL_CASES,
    script:
        "../workflow/scripts/summary_table.py"


rule run_summary:
    """Run metadata of every case: preset, stop reason, particle counts, reductions."""
    input:
        runs=expand(f"{RESULTS}/sim/{{case}}/run.json", case=ALL_CASE_NAMES),
        code=plot_code("tables"),
    output:
        tsv=f"{RESULTS}/tables/runs.tsv",
        markdown=f"{RESULTS}/tables/runs.md",
        html=report(
            f"{RESULTS}/tables/runs.html",
            caption="../report/run_summary.rst",
            category="Run metadata",
            labels={"table": "runs and reductions"},
        ),
    log:
        f"{LOGS}/figures/run_summary.log",
    conda:
        ENV
    params:
        cases=ALL_CASES,
        study=config["study"],
    script:
        "../workflow/scripts/summary_table.py"


rule movies:
    """Supporting movies of one case: extruder filling, and one AM and one BC particle path."""
    input:
        snapshots=rules.simulate.output.snapshots,
        geometry=rules.geometry.output.geometry,
        code=plot_code("movies"),
    output:
        filling=report(
            f"{RESULTS}/movies/{{case}}_filling.gif",
            caption="../report/movie_filling.rst",
            category="Movies",
            labels={"case": "{case}", "movie": "filling"},
        ),
        trajectory=report(
            f"{RESULTS}/movies/{{case}}_trajectory.gif",
            caption="../report/movie_trajectory.rst",
            category="Movies",
            labels={"case": "{case}", "movie": "particle paths"},
        ),
    log:
        f"{LOGS}/movies/{{case}}.log",
    benchmark:
        f"{BENCH}/movies/{{case}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=4000,
    params:
        case=lambda wc: CASE_BY_NAME[wc.case],
    script:
        "../workflow/scripts/movies.py"
