# Fig. 2: share of each Taylor coefficient that a snapshot basis recovers
# (paper Eq. 27). A template for study rules: copy it, rename; name each output
# the notebook writes after its parameter, and pass the config values as params.

TAYLOR_NB = "01_taylor_coefficients"


rule taylor_coefficients:
    input:
        nb=source(f"notebooks/{TAYLOR_NB}.py"),
        src=notebook_sources(f"notebooks/{TAYLOR_NB}.py"),
    output:
        **notebook_outputs(TAYLOR_NB),
        out_csv="results/data/taylor_coefficients.csv",
        out_fig=report(
            "results/figures/fig02_taylor.png",
            caption="../report/fig02_taylor.rst",
            category="Taylor coefficients (Fig. 2)",
        ),
        pdf="results/figures/fig02_taylor.pdf",
    log:
        log_path(TAYLOR_NB),
    threads: 1
    params:
        taylor=yaml_param("taylor", config["taylor"]),
        outputs=output_options,
    shell:
        notebook_shell("-y {params.taylor:q}")
