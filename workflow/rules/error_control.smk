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
ERROR_CONTROL_SYSTEMS = list(
    ErrorControlSettings.from_config(ERROR_CONTROL, "error_control").systems
)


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
        # Without the list of systems: adding or dropping one does not rerun the others.
        settings=json.dumps(
            {
                "grid": config["grid"],
                "error_control": {
                    key: value
                    for key, value in ERROR_CONTROL.items()
                    if key != "systems"
                },
            },
            sort_keys=True,
        ),
    shell:
        "OMP_NUM_THREADS={threads} python {input.script:q} {wildcards.system} {params.settings:q} "
        "{output.csv:q} > {log:q} 2>&1"


rule error_control:
    input:
        nb=source(f"notebooks/{ERROR_CONTROL_NB}.py"),
        src=notebook_sources(f"notebooks/{ERROR_CONTROL_NB}.py"),
        parts=expand("results/error_control/{system}.csv", system=ERROR_CONTROL_SYSTEMS),
    output:
        **notebook_outputs(ERROR_CONTROL_NB),
        table="results/tables/error_control.csv",
        scores_table="results/tables/error_control_scores.csv",
        figure=report(
            "results/figures/error_control.png",
            caption="../report/error_control.rst",
            category="Error-controlled updates",
        ),
        pdf="results/figures/error_control.pdf",
    log:
        log_path(ERROR_CONTROL_NB),
    threads: 1
    params:
        error_control=yaml_param("error_control", ERROR_CONTROL),
        parts=lambda wildcards, input: yaml_param("parts", list(input.parts)),
        outputs=output_options,
    shell:
        notebook_shell("-y {params.error_control:q}", "-y {params.parts:q}")
