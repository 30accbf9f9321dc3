# Study 1, Figs. 4-8: the seven-DOF spring-mass chain in free vibration.
# One notebook runs every (method, m) of the config: the runs take well under
# a second, so a sweep over jobs would cost more in kernel start-ups than it saves.

SPRING_NB = "02_spring_mass"
SPRING = config["spring_mass"]


def spring_mass_figures(extension):
    """Figure paths, fig04 for m = 2 (the paper numbers Figs. 4-8 for m = 2-6)."""
    return expand(
        "results/figures/fig{number:02d}_spring_mass_m{m}.{ext}",
        zip,
        number=[m + 2 for m in SPRING["m"]],
        m=SPRING["m"],
        ext=[extension] * len(SPRING["m"]),
    )


rule spring_mass:
    input:
        nb=f"notebooks/{SPRING_NB}.ipynb",
        src=PACKAGE_SOURCES,
    output:
        **notebook_outputs(SPRING_NB),
        csv="results/data/spring_mass.csv",
        errors="results/tables/spring_mass_errors.csv",
        figs=report(
            spring_mass_figures("png"),
            caption="../report/spring_mass.rst",
            category="Spring-mass chain (Figs. 4-8)",
        ),
        pdfs=spring_mass_figures("pdf"),
    params:
        n=SPRING["n"],
        mass=SPRING["mass"],
        spring=SPRING["spring"],
        T=SPRING["T"],
        dt=SPRING["dt"],
        backtrack=SPRING["backtrack"],
        form=SPRING["form"],
        step=config["grid"]["step"],
        samples=config["grid"]["samples"],
        methods=yaml_param("methods", SPRING["methods"]),
        m=yaml_param("m", SPRING["m"]),
        figs=lambda wildcards, output: yaml_param("figs", list(output.figs)),
    log:
        log_path(SPRING_NB),
    threads: 1
    shell:
        notebook_shell(
            "-p n {params.n}",
            "-p mass {params.mass}",
            "-p spring {params.spring}",
            "-p T {params.T}",
            "-p dt {params.dt}",
            "-p backtrack {params.backtrack}",
            "-r form {params.form:q}",
            "-p grid_step {params.step}",
            "-p grid_samples {params.samples}",
            "-y {params.methods:q}",
            "-y {params.m:q}",
            "-y {params.figs:q}",
            "-r out_csv {output.csv:q}",
            "-r out_errors {output.errors:q}",
        )
