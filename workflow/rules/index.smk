# The front page of a run (results/index.html): every notebook with the question it
# answers, its first finding and links to its figures and tables, read from the
# executed notebooks (reducedbasis_studies.index_page).


# (notebook_entry: common.smk)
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
