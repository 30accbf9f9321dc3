# Reproduction of Das, Utku & Wada (1990): entry point only.
#   snakemake -c2                                   # the paper's settings
#   snakemake -c2 --configfile config/test.yaml     # a quick run
#   snakemake -c2 benchmarks                        # benchmark-grade runs: results/benchmarks/
# Rules live in workflow/rules/*.smk; outputs are described in docs/outputs.md.
#
# snakemake --lint: the one finding left is "Specify a conda environment or
# container for each rule". It does not apply: every rule runs in the single
# pip environment of environment.txt, which the README's set-up step installs
# (the machines this runs on have no conda). .ci/run checks that it is the
# only finding.

import os

from snakemake.utils import min_version, validate

from reducedbasis_studies.config import check_benchmarks, check_schema, validate_config

min_version("9.0")


# The repository is the directory of this file (also when the workflow is used as a module).
configfile: os.path.join(workflow.current_basedir, "config/config.yaml")


# Stop before any job if the configuration is wrong (unknown keys, ranges,
# enums: the schema, one short line per problem; m <= n and whole multiples of
# grid.step: validate_config). Snakemake's validate then finds nothing left.
SCHEMA = os.path.join(workflow.current_basedir, "workflow/schemas/config.schema.yaml")
check_schema(config, SCHEMA)
validate(config, SCHEMA)
validate_config(config)
# The configuration of the benchmarks target: the benchmarks: sections merged
# over the everyday ones, checked the same way.
BENCHMARK_CONFIG = check_benchmarks(config, SCHEMA)


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/taylor.smk"
include: "workflow/rules/spring_mass.smk"
include: "workflow/rules/crane.smk"
include: "workflow/rules/summary.smk"
include: "workflow/rules/adaptive.smk"
include: "workflow/rules/error_control.smk"
include: "workflow/rules/scaling.smk"
include: "workflow/rules/readings.smk"
include: "workflow/rules/models.smk"
include: "workflow/rules/space_crane.smk"


# The paper's studies unless paper_studies: false; then the models from files; the summary of both.
PAPER_OUTPUTS = (
    [
        rules.taylor_coefficients.output,
        rules.spring_mass.output,
        rules.crane.output,
        rules.adaptive.output,
        rules.error_control.output,
        rules.scaling.output,  # 3-4 minutes alone with config/config.yaml (N up to 1000)
        rules.readings.output,
        rules.space_crane.output,
    ]
    if PAPER
    else []
)


include: "workflow/rules/index.smk"


rule all:
    default_target: True
    input:
        PAPER_OUTPUTS,
        expand(rules.model.output, model=MODELS),
        rules.summary.output,
        rules.index.output,


# Benchmark-grade measurements (repeated timings, the scaling study up to n = 4000,
# the full held-out grid of the error-control evaluation) on the benchmarks:
# settings; not part of the default target. Outputs under results/benchmarks/.
rule benchmarks:
    input:
        [rules.error_control_benchmark.output, rules.scaling_benchmark.output]
        if PAPER
        else [],
        rules.summary_benchmark.output,
