# The front page of a run (results/index.html): every notebook with the question it
# answers, its first finding and links to its figures and tables, read from the
# executed notebooks (reducedbasis_studies.index_page).


def _flat(items):
    """The paths of a rule's output list, nested lists flattened, as strings."""
    for item in items:
        if isinstance(item, (list, tuple)):
            yield from _flat(item)
        else:
            yield str(item)


def notebook_entry(outputs):
    """[executed notebook, [the rule's other outputs]] of one notebook rule's output list."""
    paths = list(_flat(outputs))
    notebook = next(path for path in paths if path.endswith(".ipynb"))
    return [notebook, [path for path in paths if path != notebook]]


INDEX_ENTRIES = (
    [notebook_entry(outputs) for outputs in PAPER_OUTPUTS]
    + [notebook_entry(expand(rules.model.output, model=model)) for model in MODELS]
    + [notebook_entry(rules.summary.output)]
)


rule index:
    input:
        script=source("workflow/scripts/index_page.py"),
        src=script_sources("workflow/scripts/index_page.py"),
        notebooks=[entry[0] for entry in INDEX_ENTRIES],
        files=[path for entry in INDEX_ENTRIES for path in entry[1]],
    output:
        "results/index.html",
    log:
        "results/logs/index.log",
    threads: 1
    params:
        entries=json.dumps(INDEX_ENTRIES),
    shell:
        "python {input.script:q} {output:q} {params.entries:q} > {log:q} 2>&1"
