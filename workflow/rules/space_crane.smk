# The 3-D space crane of the paper's Fig. 1: the reduced inverse dynamics of a
# small crane with every basis (the large sizes: benchmarks/space_crane.py).

SPACE_CRANE_NB = "10_space_crane"


rule space_crane:
    input:
        nb=source(f"notebooks/{SPACE_CRANE_NB}.py"),
        src=notebook_sources(f"notebooks/{SPACE_CRANE_NB}.py"),
    output:
        **notebook_outputs(SPACE_CRANE_NB),
        out_csv="results/data/space_crane.csv",
        out_runs="results/tables/space_crane_runs.csv",
        out_summary="results/tables/space_crane_summary.csv",
        out_truss=report(
            "results/figures/space_crane_truss.png",
            caption="../report/space_crane.rst",
            category="Space crane",
        ),
        out_tip=report(
            "results/figures/space_crane_tip.png",
            caption="../report/space_crane.rst",
            category="Space crane",
        ),
        out_forces=report(
            "results/figures/space_crane_lab_forces.png",
            caption="../report/space_crane.rst",
            category="Space crane",
        ),
        out_cost=report(
            "results/figures/space_crane_error_vs_cost.png",
            caption="../report/space_crane.rst",
            category="Space crane",
        ),
        out_motion="results/figures/space_crane_motion.gif",
        pdfs=expand(
            "results/figures/space_crane_{name}.pdf",
            name=["truss", "tip", "lab_forces", "error_vs_cost"],
        ),
    log:
        log_path(SPACE_CRANE_NB),
    # Early, with the other long jobs (24-31 s of one core with both Galerkin forms): started
    # last (priority -1) it was the run's tail, the other core idle (snakemake -c2 154 s).
    priority: 1
    threads: 1
    params:
        space_crane=yaml_param("space_crane", config.get("space_crane", {})),
        outputs=output_options,
    shell:
        notebook_shell("-y {params.space_crane:q}")
