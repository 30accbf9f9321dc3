# Study 1, Figs. 4-8: the seven-DOF spring-mass chain in free vibration.
# With reading: paper the figures wait for the readings rule's verdicts.
# One notebook runs every (method, m) of the config: the runs take well under
# a second, so a sweep over jobs would cost more in kernel start-ups than it saves.

SPRING_NB = "02_spring_mass"
SPRING = config["spring_mass"]


rule spring_mass:
    input:
        **reading_inputs(SPRING),
        nb=source(f"notebooks/{SPRING_NB}.py"),
        src=notebook_sources(f"notebooks/{SPRING_NB}.py"),
    output:
        **notebook_outputs(SPRING_NB),
        out_csv="results/data/spring_mass.csv",
        out_errors="results/tables/spring_mass_errors.csv",
        figs=report(
            paper_figures("spring_mass", SPRING["m"], 2, "png"),
            caption="../report/spring_mass.rst",
            category="Spring-mass chain (Figs. 4-8)",
        ),
        pdfs=paper_figures("spring_mass", SPRING["m"], 2, "pdf"),
        fig_readings=report(
            "results/figures/spring_mass_readings.png",
            caption="../report/spring_mass_readings.rst",
            category="Spring-mass chain (Figs. 4-8)",
        ),
        pdf_readings="results/figures/spring_mass_readings.pdf",
    log:
        log_path(SPRING_NB),
    threads: 1
    params:
        grid=yaml_param("grid", config["grid"]),
        spring_mass=yaml_param("spring_mass", SPRING),
        outputs=output_options,
    shell:
        notebook_shell(
            "-y {params.grid:q}", "-y {params.spring_mass:q}", *reading_option(SPRING)
        )
