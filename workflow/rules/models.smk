# Structures a user brings as matrix files (config section models:). For each
# model <name>: summary_runs (summary.smk) times every method x form x m x
# reading on it, alone on the machine, into results/tables/summary_runs_<name>.csv
# (summary_twins: their error-controlled twins, summary_twins_<name>.csv);
# the model rule below runs the notebook: the data file, the output history
# and the error-versus-cost figure. The summary rule adds the model's rows to
# summary.csv (study = <name>). The files are read and checked when the
# configuration is (validate_config), before any job.

MODEL_NB = "08_model"


rule model:
    input:
        nb=source(f"notebooks/{MODEL_NB}.py"),
        src=notebook_sources(f"notebooks/{MODEL_NB}.py"),
        runs="results/tables/summary_runs_{model}.csv",
        twins="results/tables/summary_twins_{model}.csv",
        files=lambda wildcards: model_file_paths(MODELS[wildcards.model]),
    output:
        nb=f"results/notebooks/{MODEL_NB}_{{model}}.ipynb",
        html=f"results/notebooks/{MODEL_NB}_{{model}}.html",
        out_csv="results/data/{model}.csv",
        fig_output=report(
            "results/figures/model_{model}_output.png",
            caption="../report/model_output.rst",
            category="Models from files",
        ),
        pdf_output="results/figures/model_{model}_output.pdf",
        fig_cost=report(
            "results/figures/model_{model}_error_vs_cost.png",
            caption="../report/model_error_vs_cost.rst",
            category="Models from files",
        ),
        pdf_cost="results/figures/model_{model}_error_vs_cost.pdf",
    log:
        f"results/logs/{MODEL_NB}_{{model}}.log",
    wildcard_constraints:
        model="|".join(MODELS) or "no-model-is-configured",
    threads: 1
    params:
        name=lambda wildcards: wildcards.model,
        grid=yaml_param("grid", config["grid"]),
        model=lambda wildcards: yaml_param("model", MODELS[wildcards.model]),
        outputs=output_options,
    shell:
        notebook_shell(
            "-r name {params.name:q}",
            "-y {params.grid:q}",
            "-y {params.model:q}",
            "-r runs {input.runs:q}",
            "-r twins {input.twins:q}",
        )
