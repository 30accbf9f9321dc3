# Large cranes (issue 6): how the unreduced and the reduced solvers scale with
# the crane size n = 4N, on the family CraneParameters.scaled(N). One notebook
# times every solver on every size with one BLAS thread (OMP_NUM_THREADS=1).
# The everyday sweep (n <= 200) runs on one core beside the other jobs: a busy
# neighbour core moved its wall times by a median 6 % (0.79-1.66x), two runs
# alone by 2 % (0.71-1.71x), so running alone bought no precision and cost the
# pipeline its longest idle core. The benchmarks target's sweep, where the
# issue's speed targets are read, runs alone (threads: ALL_CORES).
# The everyday sweep of config/config.yaml (N up to 50) takes about a minute on
# the 2-core development machine, the benchmarks target's (N up to 1000, rule
# scaling_benchmark below) 3-4 minutes; config/test.yaml runs N = 2, 3 only.

from reducedbasis_studies.settings.beyond import settings_from_config

SCALING_NB = "05_scaling"
SCALING = config["scaling"]
settings_from_config(
    config
)  # cross-field checks (steps divide grid.step, ...) before any job


rule scaling:
    input:
        nb=source(f"notebooks/{SCALING_NB}.py"),
        src=notebook_sources(f"notebooks/{SCALING_NB}.py"),
    output:
        **scaling_outputs("results"),
    log:
        log_path(SCALING_NB),
    threads: 1
    params:
        grid=yaml_param("grid", config["grid"]),
        scaling=yaml_param("scaling", SCALING),
        outputs=output_options,
    shell:
        # One BLAS thread whatever the job's threads (notebook_shell exports {threads}).
        notebook_shell("-y {params.grid:q}", "-y {params.scaling:q}").replace(
            "={threads}", "=1"
        )


# snakemake -c2 benchmarks: the sweep on the benchmarks: settings (n up to 4000,
# where the issue's targets are read) into results/benchmarks/.
use rule scaling as scaling_benchmark with:
    output:
        **scaling_outputs(BENCHMARKS),
    log:
        log_path(SCALING_NB, BENCHMARKS),
    threads: ALL_CORES  # alone on the machine: the speed targets are read here
    params:
        grid=yaml_param("grid", config["grid"]),
        scaling=yaml_param("scaling", BENCHMARK_CONFIG["scaling"]),
        outputs=output_options,
