"""benchmarks/space_crane.py on the default crane over an 8-s manoeuvre: its three tables and their targets."""

import importlib.util
from pathlib import Path

import pandas as pd

from reducedbasis.models.space_crane import SpaceCraneParameters

PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "space_crane.py"
SPEC = importlib.util.spec_from_file_location("space_crane_benchmark", PATH)
bench = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(bench)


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
