# Fig. 2: share of each Taylor coefficient that a snapshot basis recovers
# (paper Eq. 27). A template for study rules: copy it, rename, and list the
# notebook's parameters in params and in the notebook_shell(...) options.

TAYLOR_NB = "01_taylor_coefficients"


rule taylor_coefficients:
    input:
        nb=source(f"notebooks/{TAYLOR_NB}.py"),
        src=notebook_sources(f"notebooks/{TAYLOR_NB}.py"),
    output:
        **notebook_outputs(TAYLOR_NB),
        csv="results/data/taylor_coefficients.csv",
        fig=report(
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
    shell:
        notebook_shell(
            "-y {params.taylor:q}",
            "-r out_csv {output.csv:q}",
            "-r out_fig {output.fig:q}",
        )
