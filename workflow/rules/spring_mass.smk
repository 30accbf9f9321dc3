# Study 1, Figs. 4-8: the seven-DOF spring-mass chain in free vibration.
# One notebook runs every (method, m) of the config: the runs take well under
# a second, so a sweep over jobs would cost more in kernel start-ups than it saves.

SPRING_NB = "02_spring_mass"
SPRING = config["spring_mass"]


rule spring_mass:
    input:
        nb=f"notebooks/{SPRING_NB}.ipynb",
        src=notebook_sources(f"notebooks/{SPRING_NB}.ipynb"),
    output:
        **notebook_outputs(SPRING_NB),
        csv="results/data/spring_mass.csv",
        errors="results/tables/spring_mass_errors.csv",
        figs=report(
            paper_figures("spring_mass", SPRING["m"], 2, "png"),
            caption="../report/spring_mass.rst",
            category="Spring-mass chain (Figs. 4-8)",
        ),
        pdfs=paper_figures("spring_mass", SPRING["m"], 2, "pdf"),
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
