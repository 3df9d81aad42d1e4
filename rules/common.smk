# Validation of config and case matrix (before any job), and path helpers.
from cathode_dem.config import ConfigError, validate
from cathode_dem.runplan import PLAN_CONFIG_KEYS

try:
    CASES = validate(config)
except ConfigError as err:
    sys.stderr.write(f"Configuration error: {err}\n")
    sys.exit(1)

CASE_NAMES = [c["case"] for c in CASES]
CASE_BY_NAME = {c["case"]: c for c in CASES}
STUDY = config["study"]["name"]
RESULTS = f"results/{STUDY}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
# The software of every rule, for `--sdm conda` on clusters (local runs use .venv).
ENV = "../envs/cathode-dem.yaml"


wildcard_constraints:
    case="|".join(CASE_NAMES),


def study_outputs():
    """Everything the study produces: per-case results, tables, figures and movies.

    Called by rule all only, after rules/figures.smk has defined figure_outputs.
    """
    outputs = [f"{RESULTS}/cases.tsv", f"{RESULTS}/properties.tsv"]
    outputs += expand(f"{RESULTS}/sim/{{case}}/run.json", case=CASE_NAMES)
    outputs += expand(f"{RESULTS}/structure/{{case}}.json", case=CASE_NAMES)
    return outputs + figure_outputs()


def plan_config():
    """The config sections the run plan reads (study: only its name and seed)."""
    out = {k: config[k] for k in PLAN_CONFIG_KEYS}
    out["study"] = {k: config["study"][k] for k in ("name", "seed")}
    return out
