# Which window-start reading the paper's figures use: path derivatives and
# snapshots under the four (start, source) readings in both studies, measured
# and judged against the paper's printed axes and text.

READINGS_NB = "07_readings"


rule readings:
    input:
        nb=source(f"notebooks/{READINGS_NB}.py"),
        src=notebook_sources(f"notebooks/{READINGS_NB}.py"),
    output:
        **notebook_outputs(READINGS_NB),
        out_csv="results/tables/readings.csv",
        out_verdicts=READINGS_VERDICTS,
        figs=report(
            expand(
                "results/figures/readings_err_max_{study}.png",
                study=["spring_mass", "crane"],
            ),
            caption="../report/readings.rst",
            category="Window-start readings",
        ),
    log:
        log_path(READINGS_NB),
    # First: the two studies' figures wait for its verdicts, and the crane is the longest job.
    priority: 2
    threads: 1
    params:
        grid=yaml_param("grid", config["grid"]),
        spring_mass=yaml_param("spring_mass", without_reading(config["spring_mass"])),
        crane=yaml_param("crane", without_reading(config["crane"])),
        outputs=output_options,
    shell:
        notebook_shell(
            "-y {params.grid:q}", "-y {params.spring_mass:q}", "-y {params.crane:q}"
        )
