"""reducedbasis_studies: the studies of the pipeline, built on the library.

The library (:mod:`reducedbasis`) never imports this package. Each study has
its module (``spring_mass``, ``crane`` with ``crane_cost``, ``crane_checks``
and ``crane_figures``, ``summary``, ``adaptive``, ``scaling`` with
``scaling_solvers``, ``taylor``); ``runs`` holds the shared run machinery,
``setups`` the studies the summary knows, ``config`` the cross-field checks of
the workflow configuration and ``figures`` the study figures.
"""
