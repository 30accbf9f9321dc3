# Error versus cost over every basis method (issue: summary table), and the
# update-interval x snapshot-spacing sweep of the snapshot method.
#
#   summary_runs  one job per study, alone on the machine: every method x form
#                 x m, errors + flop counts + median wall times
#   summary_twins one job per study, on one core beside the others: the
#                 error-controlled twins of those runs (no finding reads their
#                 wall times; in summary_runs they were 27 of its 30 s on the
#                 crane, with the other core idle)
#   sweep         one job per study, every (T, dt) point in one process (one
#                 Python start-up): err_max and total flops, or the reason the
#                 run failed, one file per point
#   summary       the notebook: summary.csv/.md, the error-versus-cost figure
#                 and the sweep heat maps

SUMMARY_NB = "04_summary"
# The paper's studies (the sweep runs on these), then the models from files.
PAPER_STUDIES = [
    study for study in ("spring_mass", "crane") if PAPER and study in config
]
SUMMARY_STUDIES = PAPER_STUDIES + list(MODELS)
# The space crane's rows come from its own notebook's runs (results/tables/space_crane_summary.csv).
SUMMARY_TABLE_STUDIES = SUMMARY_STUDIES + (
    ["space_crane"] if PAPER and "space_crane" in config else []
)
SWEEP = config["sweep"]


# (T, dt) of each sweep point, in the order of expand(T=..., dt=...).
SWEEP_POINTS = [(T, dt) for T in SWEEP["T"] for dt in SWEEP["dt"]]
SWEEP_FILES = expand(
    "results/sweeps/{study}/T{T}_dt{dt}.csv",
    study=PAPER_STUDIES,
    T=SWEEP["T"],
    dt=SWEEP["dt"],
)


rule summary_runs:
    input:
        script=source("workflow/scripts/summary_runs.py"),
        src=script_sources("workflow/scripts/summary_runs.py"),
        files=lambda wildcards: model_file_paths(MODELS.get(wildcards.study, {})),
    output:
        csv="results/tables/summary_runs_{study}.csv",
    log:
        "results/logs/summary_runs_{study}.log",
    # First: the machine is idle at the start, so running alone costs no other job a core.
    priority: 5
    threads: ALL_CORES  # alone on the machine: the wall times are measured here
    params:
        settings=lambda wildcards: study_settings(
            config, wildcards.study, with_summary=True
        ),
        rows="fixed",
    shell:
        "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 "
        "python {input.script:q} {wildcards.study} {params.settings:q} {output.csv:q} {params.rows} "
        "> {log:q} 2>&1"


use rule summary_runs as summary_twins with:
    output:
        csv="results/tables/summary_twins_{study}.csv",
    log:
        "results/logs/summary_twins_{study}.log",
    priority: 0
    threads: 1
    params:
        rows="controlled",  # (params are replaced key by key: settings as summary_runs')


rule sweep:
    input:
        script=source("workflow/scripts/sweep.py"),
        src=script_sources("workflow/scripts/sweep.py"),
    output:
        csv=[f"results/sweeps/{{study}}/T{T}_dt{dt}.csv" for T, dt in SWEEP_POINTS],
    log:
        "results/logs/sweeps/{study}.log",
    threads: 1
    params:
        settings=lambda wildcards: study_settings(config, wildcards.study),
        m=lambda wildcards: SWEEP["m"][wildcards.study],
        points=lambda wildcards, output: json.dumps(
            [[T, dt, path] for (T, dt), path in zip(SWEEP_POINTS, output.csv)]
        ),
    shell:
        "OMP_NUM_THREADS={threads} python {input.script:q} {wildcards.study} {params.settings:q} "
        "{params.m} {params.points:q} > {log:q} 2>&1"


rule summary:
    input:
        **summary_inputs("results"),
    output:
        **summary_outputs("results"),
    log:
        log_path(SUMMARY_NB),
    threads: 1
    params:
        studies=yaml_param("studies", SUMMARY_TABLE_STUDIES),
        data_studies=yaml_param("data_studies", SUMMARY_STUDIES),
        sweep_studies=yaml_param("sweep_studies", PAPER_STUDIES),
        runs=lambda wildcards, input: yaml_param("runs", list(input.runs)),
        data=lambda wildcards, input: yaml_param("data", list(input.data)),
        data_runs=yaml_param("data_runs", data_runs(config, SUMMARY_STUDIES)),
        sweeps=lambda wildcards, input: yaml_param("sweeps", list(input.sweeps)),
        outputs=output_options,
    shell:
        notebook_shell(
            "-y {params.studies:q}",
            "-y {params.data_studies:q}",
            "-y {params.sweep_studies:q}",
            "-y {params.runs:q}",
            "-y {params.data:q}",
            "-y {params.data_runs:q}",
            "-y {params.sweeps:q}",
        )


# snakemake -c2 benchmarks: the summary's runs timed on the benchmarks: settings
# (medians of repeated runs) and the summary notebook on them, into
# results/benchmarks/; the data files and sweeps are the everyday ones.
use rule summary_runs as summary_runs_benchmark with:
    output:
        csv=f"{BENCHMARKS}/tables/summary_runs_{{study}}.csv",
    log:
        f"{BENCHMARKS}/logs/summary_runs_{{study}}.log",
    params:
        settings=lambda wildcards: study_settings(
            BENCHMARK_CONFIG, wildcards.study, with_summary=True
        ),


use rule summary_runs_benchmark as summary_twins_benchmark with:
    output:
        csv=f"{BENCHMARKS}/tables/summary_twins_{{study}}.csv",
    log:
        f"{BENCHMARKS}/logs/summary_twins_{{study}}.log",
    priority: 0
    threads: 1
    params:
        rows="controlled",


use rule summary as summary_benchmark with:
    input:
        **summary_inputs(BENCHMARKS),
    output:
        **summary_outputs(BENCHMARKS),
    log:
        log_path(SUMMARY_NB, BENCHMARKS),
