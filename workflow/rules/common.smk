# Helpers shared by the study rules. Included first by the Snakefile.
#
# Every study rule follows the same pattern (see taylor.smk, copy it):
#   input:   the source notebook, plus PACKAGE_SOURCES so that a change to the
#            package reruns every notebook that imports it;
#   output:  the executed notebook and its HTML under results/notebooks/, the
#            data files under results/data/, figures (wrapped in report()) under
#            results/figures/;
#   params:  config values, so that changing one reruns the rule;
#   log:     results/logs/<notebook>.log (papermill and nbconvert output);
#   shell:   notebook_shell(...) with one papermill parameter option per value.

import shlex
from pathlib import Path

import yaml

# The package's sources, relative to the working directory (the repository).
PACKAGE_SOURCES = sorted(
    str(path) for path in Path("src/reducedbasis").rglob("*.py")
)


def notebook_outputs(name):
    """Paths of the executed notebook and its HTML rendering for `name`."""
    return {
        "nb": f"results/notebooks/{name}.ipynb",
        "html": f"results/notebooks/{name}.html",
    }


def log_path(name):
    return f"results/logs/{name}.log"


def yaml_param(name, value):
    """One papermill `-y` argument: `name: value` as a one-line YAML mapping.

    Use for lists (papermill's `-p` would pass them as strings). Quote it in
    the shell command with `:q`, e.g. `-y {params.k:q}`.
    """
    return yaml.safe_dump({name: value}, default_flow_style=True, width=10**6).strip()


def notebook_shell(*parameter_options):
    """Shell command: run `{input.nb}` with papermill, then render it to HTML.

    `parameter_options` are papermill options with Snakemake placeholders, one
    per notebook parameter: `-p name {params.x}` for numbers, `-r name
    {output.csv:q}` for strings and paths, `-y {params.list:q}` for lists (see
    `yaml_param`). The rule must define input.nb, output.nb, log and threads.
    The executed notebook is written to {output.nb}; nbconvert writes the
    HTML beside it with the same name ({output.html}).
    """
    threads = (
        "export OMP_NUM_THREADS={threads} OPENBLAS_NUM_THREADS={threads}"
        " MKL_NUM_THREADS={threads}; "
    )
    papermill = (
        "papermill {input.nb:q} {output.nb:q} -k python3 --no-progress-bar --log-output "
        + " ".join(parameter_options)
        + " > {log:q} 2>&1"
    )
    nbconvert = "jupyter nbconvert --to html {output.nb:q} >> {log:q} 2>&1"
    return threads + papermill + " && " + nbconvert
