# Residual-triggered basis updates: the indicator against the true error, and
# adaptive schedules against fixed ones on the error-versus-cost plane.

ADAPTIVE_NB = "06_adaptive"
ADAPTIVE = config["adaptive"]
ADAPTIVE_STUDIES = [study for study in ("spring_mass", "crane") if study in config]


rule adaptive:
    input:
        nb=source(f"notebooks/{ADAPTIVE_NB}.py"),
        src=notebook_sources(f"notebooks/{ADAPTIVE_NB}.py"),
    output:
        **notebook_outputs(ADAPTIVE_NB),
        tables=expand("results/tables/adaptive_{study}.csv", study=ADAPTIVE_STUDIES),
        indicator_figs=report(
            expand(
                "results/figures/indicator_vs_error_{study}.png",
                study=ADAPTIVE_STUDIES,
            ),
            caption="../report/adaptive.rst",
            category="Residual-triggered updates",
        ),
        comparison_figs=report(
            expand(
                "results/figures/adaptive_vs_fixed_{study}.png", study=ADAPTIVE_STUDIES
            ),
            caption="../report/adaptive.rst",
            category="Residual-triggered updates",
        ),
    log:
        log_path(ADAPTIVE_NB),
    threads: 1
    params:
        studies=yaml_param("studies", ADAPTIVE_STUDIES),
        grid=yaml_param("grid", config["grid"]),
        spring_mass=yaml_param("spring_mass", config.get("spring_mass", {})),
        crane=yaml_param("crane", config.get("crane", {})),
        adaptive=yaml_param("adaptive", ADAPTIVE),
        outputs=output_options,
    shell:
        notebook_shell(
            "-y {params.studies:q}",
            "-y {params.grid:q}",
            "-y {params.spring_mass:q}",
            "-y {params.crane:q}",
            "-y {params.adaptive:q}",
        )
