# Study 2, Figs. 11-14: the planar adaptive crane of docs/models.md.
# One notebook makes every run of the study (the data file's, path derivatives
# and both forms, restart/reference snapshots with backtracking, the tolerance
# and integration checks, the exact model): about a second per run, so one
# kernel does it faster than a sweep of jobs would. With reading: paper the
# figures wait for the readings rule's verdicts.

CRANE_NB = "03_crane"
CRANE = config["crane"]
CRANE_TABLES = ["errors", "jumps", "forms", "cost", "tolerance", "integration", "exact"]
CRANE_EXTRA_FIGURES = ["readings", "lab_forces", "truss", "frames", "jumps"]


rule crane:
    input:
        **reading_inputs(CRANE),
        nb=source(f"notebooks/{CRANE_NB}.py"),
        src=notebook_sources(f"notebooks/{CRANE_NB}.py"),
    output:
        **notebook_outputs(CRANE_NB),
        **{f"out_{name}": f"results/tables/crane_{name}.csv" for name in CRANE_TABLES},
        out_csv="results/data/crane.csv",
        figs=report(
            paper_figures("crane", CRANE["m"], 7, "png"),
            caption="../report/crane.rst",
            category="Crane (Figs. 11-14)",
        ),
        pdfs=paper_figures("crane", CRANE["m"], 7, "pdf"),
        fig_readings=report(
            "results/figures/crane_readings.png",
            caption="../report/crane_readings.rst",
            category="Crane (Figs. 11-14)",
        ),
        fig_lab_forces=report(
            "results/figures/crane_lab_forces.png",
            caption="../report/crane_lab_forces.rst",
            category="Crane (Figs. 11-14)",
        ),
        fig_truss=report(
            "results/figures/crane_truss.png",
            caption="../report/crane_truss.rst",
            category="Crane (Figs. 11-14)",
        ),
        fig_frames=report(
            "results/figures/crane_frames.png",
            caption="../report/crane_frames.rst",
            category="Crane (Figs. 11-14)",
        ),
        fig_jumps=report(
            "results/figures/crane_jumps.png",
            caption="../report/crane_jumps.rst",
            category="Crane (Figs. 11-14)",
        ),
        fig_motion="results/figures/crane_motion.gif",
        extra_pdfs=[f"results/figures/crane_{name}.pdf" for name in CRANE_EXTRA_FIGURES],
    log:
        log_path(CRANE_NB),
    # Next after the readings: the longest job on the way to the summary.
    priority: 1
    threads: 1
    params:
        grid=yaml_param("grid", config["grid"]),
        crane=yaml_param("crane", CRANE),
        outputs=output_options,
    shell:
        notebook_shell(
            "-y {params.grid:q}", "-y {params.crane:q}", *reading_option(CRANE)
        )
