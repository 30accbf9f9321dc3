# Error-controlled basis updates on held-out systems (issue 15): the achieved
# error against the requested one, and the cost against the cheapest fixed
# schedule that meets the same target. Operation counts only (no wall times),
# so its jobs run beside other jobs.
#
#   error_control_system  one job per held-out system: every method x m x
#                         basis growth x target, and the fixed schedules
#   error_control         the notebook: the table, its scores and the figure

ERROR_CONTROL_NB = "09_error_control"
ERROR_CONTROL = config.get("error_control", {})
ERROR_CONTROL_SYSTEMS = held_out_systems(config)


rule error_control_system:
    input:
        script=source("workflow/scripts/error_control_system.py"),
        src=script_sources("workflow/scripts/error_control_system.py"),
    output:
        csv="results/error_control/{system}.csv",
    log:
        "results/logs/error_control/{system}.log",
    wildcard_constraints:
        system="|".join(re.escape(name) for name in ERROR_CONTROL_SYSTEMS),
    threads: 1
    params:
        settings=held_out_settings(config),
    shell:
        "OMP_NUM_THREADS={threads} python {input.script:q} {wildcards.system} {params.settings:q} "
        "{output.csv:q} > {log:q} 2>&1"


rule error_control:
    input:
        **error_control_inputs("results", ERROR_CONTROL_SYSTEMS),
    output:
        **error_control_outputs("results"),
    log:
        log_path(ERROR_CONTROL_NB),
    threads: 1
    params:
        error_control=yaml_param("error_control", ERROR_CONTROL),
        parts=lambda wildcards, input: yaml_param("parts", list(input.parts)),
        outputs=output_options,
    shell:
        notebook_shell("-y {params.error_control:q}", "-y {params.parts:q}")


# snakemake -c2 benchmarks: the evaluation on the benchmarks: settings (the full
# held-out grid) into results/benchmarks/.
BENCHMARK_SYSTEMS = held_out_systems(BENCHMARK_CONFIG)


use rule error_control_system as error_control_system_benchmark with:
    output:
        csv=f"{BENCHMARKS}/error_control/{{system}}.csv",
    log:
        f"{BENCHMARKS}/logs/error_control/{{system}}.log",
    wildcard_constraints:
        system="|".join(re.escape(name) for name in BENCHMARK_SYSTEMS),
    params:
        settings=held_out_settings(BENCHMARK_CONFIG),


use rule error_control as error_control_benchmark with:
    input:
        **error_control_inputs(BENCHMARKS, BENCHMARK_SYSTEMS),
    output:
        **error_control_outputs(BENCHMARKS),
    log:
        log_path(ERROR_CONTROL_NB, BENCHMARKS),
    params:
        error_control=yaml_param(
            "error_control", BENCHMARK_CONFIG.get("error_control", {})
        ),
        parts=lambda wildcards, input: yaml_param("parts", list(input.parts)),
        outputs=output_options,
