"""Which window-start reading the paper's figures use, measured from its own material.

The paper leaves open where a window's state comes from ("from the reduced
basis simulation for t < t0, from the simulation of the unreduced equation
set, or as initial conditions"). :data:`READINGS` are the four combinations of
``start`` and ``source`` (``docs/methods.md``, "Readings"). For each study,
:func:`reading_study` runs path derivatives and snapshots at every basis size
under every reading, :func:`readings_table` measures each run
(``results/tables/readings.csv``), :func:`reading_verdicts` tests the paper's
statements per reading, and :func:`select_paper_reading` picks, by the rule
written there, the reading under which the paper's figures and statements come
out.

The evidence is the paper's: the printed y-axis ranges of Figs. 4-8
(:data:`PRINTED_AXES`, the spring-mass chain), and, for the crane, whose
figures give no discriminating axes, its text: increasing m betters the
solution; "small jump discontinuities ... occur at time points where the
reduced basis is updated"; backtracking (b = 0.01, 0.02 s) "was the most we
could do to minimize such discontinuities".
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import err_max, err_rms
from reducedbasis.systems import SecondOrderSystem

from .findings import falls_monotonically
from .runs import RunSpec, StudyResult, run_study
from .settings import PAPER_METHODS, PAPER_READING, READINGS, CraneSettings, SpringMassSettings, method_readings

__all__ = [
    "READINGS",
    "PAPER_METHODS",
    "PRINTED_AXES",
    "READINGS_COLUMNS",
    "JUMP_FLOOR",
    "reading_specs",
    "reading_study",
    "readings_table",
    "reading_verdicts",
    "select_paper_reading",
    "mark_paper_reading",
    "PRACTICAL_READING",
    "reading_rows",
    "reading_label",
    "reading_frame",
    "figure_reading",
    "drawn_reading",
    "figure_methods",
]

#: The reading a user can run: each window from the reduced state reached, its basis built there.
PRACTICAL_READING = READINGS[0]
#: Printed y-axis range of ||u|| (m) in the paper's Figs. 4-8, by basis size m.
PRINTED_AXES = {2: (0.0, 1.0), 3: (0.2, 1.0), 4: (0.3, 1.2), 5: (0.4, 1.0), 6: (0.4, 1.0)}
#: Columns of readings.csv.
READINGS_COLUMNS = ["study", "method", "m", "start", "source", "b", "err_max", "err_rms", "reduced_min",
                    "reduced_max", "jump_max", "jump_max_relative", "within_axes", "paper_reading"]
#: A jump of the plotted quantity below this fraction of its peak is round-off, not a jump.
JUMP_FLOOR = 1e-9
#: Slack of the axis test: a curve touching an axis limit is inside (m).
AXIS_SLACK = 1e-9

Quantity = Callable[[np.ndarray], np.ndarray]


def reading_specs(sizes: Sequence[int], T: float, dt: float, backtracks: Sequence[float] = (0.0,),
                  methods: Sequence[str] = PAPER_METHODS) -> list[RunSpec]:
    """Every method x basis size x reading x backtrack time, standard form.

    Examples
    --------
    >>> len(reading_specs([2, 3], 0.4, 0.005))
    16
    """
    return [RunSpec(method, int(m), T=T, dt=dt, backtrack=float(b), source=source, start=start)
            for method in methods for start, source in READINGS for b in backtracks for m in sizes]


def reading_study(study: str, system: SecondOrderSystem, grid: TimeGrid, sizes: Sequence[int], T: float,
                  dt: float, backtracks: Sequence[float] = (0.0,), **options) -> StudyResult:
    """The unreduced run and every run of :func:`reading_specs` (``options``: tolerances)."""
    return run_study(study, system, grid, reading_specs(sizes, T, dt, backtracks), **options)


def _state_quantity(quantity: Quantity, state: np.ndarray) -> float:
    return float(np.asarray(quantity(np.asarray(state)[:, None])).reshape(-1)[0])


def readings_table(result: StudyResult, quantity: Quantity,
                   axes: Mapping[int, tuple[float, float]] | None = None) -> pd.DataFrame:
    """One row per run of ``result``: errors, range and jumps of the plotted quantity.

    Parameters
    ----------
    result : StudyResult
        From :func:`reading_study`.
    quantity : callable
        ``(n, n_t)`` deflections -> ``(n_t,)`` plotted quantity (m).
    axes : mapping, optional
        Printed y-axis range per basis size; ``within_axes`` says whether the
        unreduced and the reduced curve both lie inside it (empty without).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`READINGS_COLUMNS`: ``err_max``, ``err_rms`` of the
        plotted quantity (m); ``reduced_min``, ``reduced_max``: its range over
        time (m); ``jump_max``: largest ``|jump|`` of it at an update (m), and
        relative to the unreduced peak; ``paper_reading`` False (see
        :func:`mark_paper_reading`).
    """
    full = quantity(result.full.u)
    peak = float(np.max(np.abs(full)))
    rows = []
    for spec, run in result.runs:
        reduced = quantity(run.u)
        jumps = [abs(w.jump(lambda state: _state_quantity(quantity, state))) for w in run.windows[1:]]
        jump = max(jumps, default=0.0)
        within = None
        if axes is not None and spec.m in axes:
            low, high = axes[spec.m]
            within = bool(min(full.min(), reduced.min()) >= low - AXIS_SLACK
                          and max(full.max(), reduced.max()) <= high + AXIS_SLACK)
        rows.append({
            "study": result.study, "method": spec.method, "m": spec.m, "start": spec.start,
            "source": spec.source, "b": spec.backtrack, "err_max": err_max(reduced, full),
            "err_rms": err_rms(reduced, full), "reduced_min": float(reduced.min()),
            "reduced_max": float(reduced.max()), "jump_max": jump, "jump_max_relative": jump / peak,
            "within_axes": within, "paper_reading": False,
        })
    return pd.DataFrame(rows, columns=READINGS_COLUMNS)


def reading_verdicts(table: pd.DataFrame) -> pd.DataFrame:
    """The paper's statements tested per reading (b = 0, and backtracking against b = 0).

    Returns
    -------
    pandas.DataFrame
        One row per (study, start, source): ``falls_<method>`` (err_max
        falls monotonically with m), ``suggested_better`` (sizes at which
        snapshots have the smaller err_max) and ``sizes``; ``within_axes``
        (every curve of both methods inside the printed axes; empty without
        axes); ``jumps_appear`` (some update jumps by more than
        :data:`JUMP_FLOOR` of the peak, i.e. more than round-off),
        ``jump_relative`` (largest, b = 0), ``backtracking_reduces``
        (sizes at which the largest backtracked jump is below the b = 0 one)
        and ``backtracked_sizes``.
    """
    rows = []
    for (study, start, source), group in table.groupby(["study", "start", "source"], sort=False):
        plain = group[group.b == 0]
        row = {"study": study, "start": start, "source": source}
        for method in PAPER_METHODS:
            errors = plain[plain.method == method].sort_values("m").err_max
            row[f"falls_{method}"] = falls_monotonically(errors.to_numpy())
        paths = plain[plain.method == "path_derivatives"].set_index("m").err_max
        snaps = plain[plain.method == "snapshots"].set_index("m").err_max
        common = [m for m in snaps.index if m in paths.index]
        row["suggested_better"] = int(sum(snaps[m] < paths[m] for m in common))
        row["sizes"] = len(common)
        within = plain.within_axes.dropna()
        row["within_axes"] = bool(within.all()) if len(within) == len(plain) and len(plain) else None
        row["jump_relative"] = float(plain.jump_max_relative.max()) if len(plain) else np.nan
        row["jumps_appear"] = bool(row["jump_relative"] > JUMP_FLOOR)
        backtracked = group[group.b > 0]
        reduced, sizes = 0, 0
        for (method, m), runs in backtracked.groupby(["method", "m"]):
            base = plain[(plain.method == method) & (plain.m == m)]
            if len(base):
                sizes += 1
                reduced += int(runs.jump_max.max() < base.jump_max.iloc[0])
        row["backtracking_reduces"], row["backtracked_sizes"] = reduced, sizes
        rows.append(row)
    return pd.DataFrame(rows)


def select_paper_reading(verdicts: pd.DataFrame) -> tuple[str, str]:
    """The one reading under which the paper's figures and statements come out, by a fixed rule.

    The paper used one procedure for both studies, so one reading is chosen
    from all of them. Each reading is scored by these criteria, in this
    order (higher first); the best-scoring reading wins, ties going to the
    earlier reading of :data:`READINGS`:

    1. every curve inside the paper's printed axes, in every study that has
       them (the spring-mass chain's Figs. 4-8): the only evidence that can
       tell the readings apart number by number;
    2. err_max falls monotonically with m, counted over methods and studies
       ("increasing m betters the solution");
    3. jumps appear at the updates of the studies without printed axes (the
       crane: "small jump discontinuities ... occur at time points where the
       reduced basis is updated");
    4. backtracking makes the jumps smaller at more sizes ("the most we
       could do to minimize such discontinuities");
    5. snapshots better at more sizes ("only marginally better in most cases").

    No threshold is chosen here: each criterion is a yes/no or a count.

    Returns
    -------
    (start, source)

    Raises
    ------
    ValueError
        If ``verdicts`` is empty.
    """
    if verdicts.empty:
        raise ValueError("verdicts hold no reading")
    order = {reading: index for index, reading in enumerate(READINGS)}
    scores = {}
    for (start, source), rows in verdicts.groupby(["start", "source"], sort=False):
        with_axes = rows[rows.within_axes.notna()]
        without_axes = rows[rows.within_axes.isna()]
        scores[(start, source)] = (
            bool(len(with_axes)) and bool(with_axes.within_axes.astype(bool).all()),
            int(sum(rows[f"falls_{method}"].astype(bool).sum() for method in PAPER_METHODS)),
            bool(len(without_axes)) and bool(without_axes.jumps_appear.astype(bool).all()),
            int(rows.backtracking_reduces.sum()),
            int(rows.suggested_better.sum()),
            -order[(start, source)],
        )
    return max(scores, key=scores.get)


def mark_paper_reading(table: pd.DataFrame, reading: tuple[str, str]) -> pd.DataFrame:
    """``table`` with ``paper_reading`` True exactly on the rows of ``reading``."""
    start, source = reading
    return table.assign(paper_reading=(table.start == start) & (table.source == source))


def reading_rows(table: pd.DataFrame, reading: tuple[str, str]) -> pd.DataFrame:
    """The rows of ``table`` (columns ``start``, ``source``) of one ``(start, source)`` reading."""
    start, source = reading
    return table[(table.start == start) & (table.source == source)]


def reading_frame(frame: pd.DataFrame, reading: tuple[str, str], m: int | None = None) -> pd.DataFrame:
    """A study data file's ``full`` rows and the rows of one reading (of basis size ``m`` if given)."""
    rows = reading_rows(frame, reading)
    if m is not None:
        rows = rows[rows.m == m]
    return pd.concat([frame[frame.method == "full"], rows])


def reading_label(reading: tuple[str, str]) -> str:
    """``"(start, source)"``, as the notebooks and figure titles name a reading.

    Examples
    --------
    >>> reading_label(("unreduced", "reference"))
    '(unreduced, reference)'
    """
    return "({}, {})".format(*reading)


def figure_reading(setting: str | tuple[str, str], verdicts: pd.DataFrame | None) -> tuple[str, str]:
    """The reading a study's figures are drawn under.

    Parameters
    ----------
    setting : "paper" or (start, source)
        The study's ``reading`` setting
        (:func:`~reducedbasis_studies.settings.reading_setting`).
    verdicts : pandas.DataFrame or None
        ``readings_verdicts.csv`` (:func:`reading_verdicts`); needed for ``"paper"``.

    Returns
    -------
    (start, source)
        ``setting`` itself, or for ``"paper"`` :func:`select_paper_reading` of ``verdicts``.

    Raises
    ------
    ValueError
        For ``"paper"`` without verdicts.
    """
    if setting != PAPER_READING:
        return tuple(setting)  # type: ignore[return-value]
    if verdicts is None:
        raise ValueError("verdicts are needed for reading = 'paper' (results/tables/readings_verdicts.csv)")
    return select_paper_reading(verdicts)


def drawn_reading(setting: str | tuple[str, str], verdicts_path, key: str, figures: str,
                  methods: Sequence[str] = PAPER_METHODS) -> tuple[tuple[str, str], str]:
    """A study notebook's figures' reading (:func:`figure_reading`) and the sentence that names it.

    ``verdicts_path`` (``readings_verdicts.csv``) is read only for ``"paper"``;
    ``key`` is the config key of the setting, ``figures`` what the notebook
    draws (e.g. ``"Figs. 4–8"``), ``methods`` the study's. The readings
    study selects a reading for the paper's two methods; when ``methods``
    holds neither, ``"paper"`` means the only reading the others run under,
    ``(reduced, restart)``, so that the default reading leaves every method
    drawable.

    Examples
    --------
    >>> drawn_reading("paper", None, "crane.reading", "Figs. 11–14", ["modal"])[0]
    ('reduced', 'restart')
    """
    paper = setting == PAPER_READING
    if paper and not set(methods) & set(PAPER_METHODS):
        judged = " and ".join(name.replace("_", " ") for name in PAPER_METHODS)
        return READINGS[0], (f"{figures} are drawn under the reading **{reading_label(READINGS[0])}**: the "
                             f"readings study selects one for {judged}, and "
                             f"{key.split('.')[0]}.methods = {list(methods)} holds neither; the other methods "
                             f"run under this reading only.")
    reading = figure_reading(setting, pd.read_csv(verdicts_path) if paper else None)
    chosen = ("selected by the readings study (notebook 07) from the paper's figures and text" if paper
              else f"set by {key}")
    return reading, f"{figures} are drawn under the reading **{reading_label(reading)}**, {chosen}."


def figure_methods(settings: SpringMassSettings | CraneSettings,
                   reading: tuple[str, str] = PRACTICAL_READING) -> list[str]:
    """The reduced methods a figure under ``reading`` shows.

    The chain's figures show the paper's two methods if run, else every
    method run; the crane's every method of ``methods``. Only methods run
    under ``reading`` are drawn (the others run under ``(reduced, restart)``
    only, :func:`~reducedbasis_studies.settings.method_readings`).

    Examples
    --------
    >>> figure_methods(SpringMassSettings()), figure_methods(SpringMassSettings(methods=("modal",)))
    (['path_derivatives', 'snapshots'], ['modal'])
    >>> figure_methods(CraneSettings(methods=("snapshots", "ritz")), ("unreduced", "reference"))
    ['snapshots']
    """
    methods = list(settings.methods)
    if isinstance(settings, SpringMassSettings):
        methods = [name for name in PAPER_METHODS if name in methods] or methods
    return [name for name in methods if reading in method_readings(name)]
