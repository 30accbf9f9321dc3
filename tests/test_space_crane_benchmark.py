"""benchmarks/space_crane.py on the default crane over an 8-s manoeuvre: its three tables and their targets."""

import pandas as pd

from reducedbasis.models.space_crane import SpaceCraneParameters
from script_modules import load_script

bench = load_script("benchmarks/space_crane.py", "space_crane_benchmark")
tuning = load_script("benchmarks/space_crane_tuning.py", "space_crane_tuning")


def test_the_benchmark_writes_its_tables(tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "REPORT", SpaceCraneParameters(duration=8.0))
    monkeypatch.setattr(bench, "CHOSEN", {**bench.CHOSEN, "T": 4.0})
    monkeypatch.setattr(bench, "COMPARED", (bench.CHOSEN | {"T": 4.0}, bench.CHOSEN | {"T": 4.0, "points": 1},
                                            bench.CHOSEN | {"T": 4.0, "points": 1, "method": "pod"}))
    monkeypatch.setattr(bench, "SCALING_SEGMENTS", (1, 2))
    monkeypatch.setattr(bench, "SCALING_STEPS", 2)
    monkeypatch.setattr(bench, "SLOPE_FROM_N", 1)
    monkeypatch.setattr(bench, "FRESH_PROCESSES", False)
    targets = bench.main(str(tmp_path / "sc"), repeats=1)
    runs = pd.read_csv(tmp_path / "sc_runs.csv")
    sizes = pd.read_csv(tmp_path / "sc_scaling.csv")
    assert list(runs.method) == ["unreduced", "unreduced", "modal", "modal", "pod"]
    assert list(runs.points.fillna(0)) == [0, 0, 3, 1, 1]
    assert runs.n.unique().tolist() == [54] and {"machine_cpu", "speedup_adequate"} <= set(runs.columns)
    chosen, start_only = runs.iloc[2], runs.iloc[3]
    assert chosen.meets and chosen.tip_error < 1e-2 and not start_only.meets  # the booms turn away from the start
    assert runs.iloc[4].meets  # POD of the unreduced run (its snapshots reach the benchmark's POD basis)
    assert runs.iloc[1].tip_error < 1e-2  # the unreduced run at its coarser step
    assert sizes.n.tolist() == [54, 207] and (sizes.wall_per_step_s > 0).all()  # segments 2: struts in two
    assert len(targets) == 6 and bool(targets.met.iloc[0]) and targets.measured.notna().all()


def test_the_tuning_rule_takes_the_fewest_flops_among_settings_within_the_error_on_every_crane():
    nan = float("nan")
    rows = [  # (crane, points, m, T, tip, LAB, flops): B is cheapest but fails on one crane, C is rank-deficient
        ("default", 3, 15, 16.0, 4e-4, 4e-4, 1.0), ("n1053", 3, 15, 16.0, 6e-5, 5e-4, 9.0),  # A: meets
        ("default", 2, 15, 48.0, 9e-3, 7e-3, 1.0), ("n1053", 2, 15, 48.0, 1e-4, 1e-4, 4.0),  # B
        ("default", 3, 15, 24.0, 4e-4, 6e-4, 1.0), ("n1053", 3, 15, 24.0, nan, nan, nan),  # C
        ("default", 3, 15, 48.0, 3e-4, 2e-4, 1.0), ("n1053", 3, 15, 48.0, 1e-4, 3e-4, 7.0),  # D: meets, cheaper
    ]
    table = pd.DataFrame(rows, columns=["crane", "points", "m", "T", "tip_error", "lab_force_error", "flops"])
    chosen = tuning.choose(table)
    assert chosen[chosen.chosen][["points", "T"]].drop_duplicates().values.tolist() == [[3, 48.0]]
    assert chosen.meets.tolist() == [True, True, False, True, True, False, True, True]
    tried = tuning.candidates()
    assert len(tried) == 45 and {"points": 3, "m": 15, "T": 16.0} in tried  # the first setting is among them


def test_the_tuning_script_writes_its_table_and_marks_one_setting(tmp_path, monkeypatch):
    monkeypatch.setattr(tuning, "TUNING", {"default": SpaceCraneParameters(duration=8.0),
                                           "n1053": SpaceCraneParameters(duration=8.0, segments=2)})
    monkeypatch.setattr(tuning, "POINTS", (1, 3))
    monkeypatch.setattr(tuning, "SIZES", (15,))
    monkeypatch.setattr(tuning, "WINDOWS", (4.0, 8.0))
    monkeypatch.setattr(tuning, "TUNING_ERROR", 1e-2)
    tuning.main(str(tmp_path / "tuning.csv"))
    table = pd.read_csv(tmp_path / "tuning.csv")
    assert len(table) == 8 and set(table.n) == {54, 207} and "machine_cpu" in table
    assert (table.status == "ok").all() and (table.flops > 0).all()
    chosen = table[table.chosen]
    assert len(chosen) == 2 and chosen.meets.all() and chosen.points.unique().tolist() == [3]  # start-only misses


def test_the_benchmark_runs_the_setting_the_tuning_tried_on_the_same_grid():
    chosen = {key: bench.CHOSEN[key] for key in ("points", "m", "T")}
    assert chosen in tuning.candidates() and bench.CHOSEN["method"] == "modal"
    assert bench.CHOSEN["reduced_step"] == tuning.REDUCED_STEP
    assert (bench.STEP, bench.EVERY) == (tuning.STEP, tuning.EVERY)  # the same unreduced reference
