import numpy as np
import pandas as pd
import pytest

from reducedbasis_studies.findings import to_markdown
from reducedbasis_studies.scaling import TABLE_COLUMNS, evaluate_targets, scaling_study
from reducedbasis_studies.scaling_findings import (
    accuracy_findings,
    accuracy_table,
    bdf_step_growth,
    breakdown_seconds,
    family_findings,
    frequency_table,
    profile_findings,
    reduced_findings,
    run_findings,
    scaling_findings,
    small_size_findings,
    target_findings,
    time_profiles,
    time_shares,
    unreduced_findings,
)
from reducedbasis_studies.settings import ScalingSettings

SETTINGS = ScalingSettings(repeats=1)


def row(solver, N, steps, wall, error, m=None, step=0.001, span=2.0, extrapolated=False, unreduced=0):
    n = 4 * N
    return {"solver": solver, "N": N, "n": n, "m": n if m is None else m, "steps": steps, "wall_s": wall,
            "wall_per_step_s": wall / steps, "flops": 1e6, "tip_err_rel": error, "step_s": step,
            "span_s": span, "wall_per_sim_s": wall / 2.0, "unreduced_steps": unreduced, "rtol": np.nan,
            "extrapolated": extrapolated, "note": ""}


def size_rows(N, bdf_steps, bdf_wall, bdf_extrapolated=False):
    """Every solver at one size; full costs 0.1 s per 1000 steps and N/10 s overall."""
    full_wall = N / 10
    return [
        row("reference", N, 20000, 1.0, 2e-5, step=1e-4),
        row("roundoff_floor", N, 2000, 0.2, 1e-12 * N),
        row("full", N, 2000, full_wall, 8e-4),
        row("full_solve_ivp", N, bdf_steps, bdf_wall, 1e-4, step=np.nan, extrapolated=bdf_extrapolated),
        row("full_solve_ivp_radau", N, 200, 2 * full_wall, 4e-4, step=np.nan),
        row("reduced_snapshots", N, 1000, full_wall / 4, 2e-3, m=6, step=0.0025, unreduced=300),
        row("reduced_global", N, 800, 0.02, 1.5e-3, m=2, step=0.0025),
        row("reduced_global_offline", N, 2000, 0.5, 1.5e-3, m=2),
    ]


# BDF runs the whole span at N = 10 and 20 (steps growing like N^2), is extrapolated at N = 50.
TABLE = pd.DataFrame(size_rows(10, 1000, 1.0) + size_rows(20, 4000, 5.0) + size_rows(50, 25000, 100.0, True),
                     columns=TABLE_COLUMNS)
BREAKDOWN = {"segments": 0.5, "projection": 0.01, "reduced_steps": 0.2, "steps": 800, "unreduced_steps": 260,
             "other": 0.29}


def details_for(N, floor=None, bdf=None):
    d = {"N": N,
         "reference": {"step": 1e-4, "estimated_error": 1e-5 * N / 10, "halving_difference": 3e-5 * N / 10,
                       "extended_precision": N >= 50, "peak_tip": 0.02, "peak_time": 1.73},
         "full_trials": {0.005: 2e-3, 0.0025: 9e-4}, "snapshot_trials": {1: 0.5, 2: 0.1, 3: 0.005},
         "global_trials": {1: 0.2, 2: 0.004}, "snapshot_breakdown": BREAKDOWN}
    if floor is not None:
        d["floor"] = {"total": floor[0], "arithmetic": floor[1], "at_coarsest_step": floor[0]}
    if bdf is not None:
        d["bdf_extrapolation"] = bdf
    return d


DETAILS = [details_for(10, (1e-12, 1e-14)), details_for(20, (3e-11, 4e-13)),
           details_for(50, (2e-11, 1.5e-11), bdf={
               "steps_per_second": 12500.0, "exponent": 2.0, "from_N": 20, "per_step_s": 0.004,
               "estimate_s": 100.0, "lower_bound_s": 4.0, "measured_span_s": 0.05, "measured_steps": 40})]


def test_accuracy_table_from_details():
    accuracy = accuracy_table(DETAILS, full_tol=1e-3)
    assert list(accuracy.N) == [10, 20, 50] and list(accuracy.n) == [40, 80, 200]
    assert list(accuracy.full_step) == [0.0025] * 3  # the step whose error met 1e-3
    assert list(accuracy.m_snapshots) == [3] * 3 and list(accuracy.m_global) == [2] * 3
    assert accuracy.floor.tolist() == [1e-12, 3e-11, 2e-11]
    assert np.isnan(accuracy_table(DETAILS, full_tol=1e-4).full_step).all()  # no step met 1e-4
    no_floor = accuracy_table([details_for(10)], full_tol=1e-3)
    assert np.isnan(no_floor.floor.iloc[0]) and np.isnan(no_floor.floor_arithmetic_only.iloc[0])


def test_bdf_step_growth_and_extrapolated_rows():
    assert bdf_step_growth(TABLE) == pytest.approx(2.0)  # 1000 -> 4000 steps from N = 10 to 20
    assert np.isnan(bdf_step_growth(TABLE[TABLE.N != 10]))  # one fully measured size only
    findings = unreduced_findings(TABLE, DETAILS, SETTINGS)
    bdf = next(f for f in findings if f.text.startswith("BDF"))
    assert bdf.values["extrapolated"] and bdf.values["steps_growth_exponent"] == pytest.approx(2.0)
    assert "4000 steps at N = 20" in bdf.text and "N^2.00 between N = 10 and 20" in bdf.text
    assert "first 0.05 s only (40 steps)" in bdf.text and "100 s (0.028 h)" in bdf.text
    assert "lower bound, one right-hand side per step: 4 s, 2e+02x the reduced_global online" in bdf.text
    radau = next(f for f in findings if f.text.startswith("Radau"))
    assert radau.values["over_full"] == pytest.approx(2.0) and "(BDF: 25000, extrapolated)" in radau.text
    # Measured over the whole span at the largest size: its wall time, no extrapolation.
    measured = TABLE[TABLE.N < 50]
    text = next(f for f in unreduced_findings(measured, DETAILS[:2], SETTINGS) if f.topic == "solve_ivp").text
    assert "at n = 80: 4000 steps, 5 s" in text and "extrapolated" not in text


def test_targets_met_and_missed():
    targets = pd.DataFrame([
        {"target": "upper", "measured": 0.5, "threshold": 1.0, "met": True, "factor": 2.0,
         "note": "n = 1..2"},
        {"target": "lower", "measured": 2.0, "threshold": 10.0, "met": False, "factor": 0.2, "note": ""},
        {"target": "negative slope", "measured": -0.3, "threshold": 1.1, "met": True,
         "factor": np.inf, "note": ""},
        {"target": "(for reference) x", "measured": 4.0, "threshold": np.nan, "met": True,
         "factor": np.nan, "note": "no target"},
    ])
    met, missed, negative, reference = target_findings(targets)
    assert met.holds is True and met.text == "upper: 0.5 against 1 (2.00x inside the threshold); n = 1..2."
    assert missed.holds is False and missed.text == "lower: 2 against 10 (off by a factor 5.00)."
    assert negative.holds and "(inside the threshold)" in negative.text
    assert reference.holds is None and reference.text == "(for reference) x: 4 (no target)."
    # On a whole table: one finding per target, the verdicts those of evaluate_targets.
    evaluated = evaluate_targets(TABLE, (40, 200))
    findings = target_findings(evaluated)
    assert [f.holds for f in findings] == [None if np.isnan(t) else bool(m)
                                           for t, m in zip(evaluated.threshold, evaluated.met)]
    speedup = findings[list(evaluated.target).index("reduced_snapshots speed-up over full at n = 200")]
    assert not speedup.holds and speedup.values["measured"] == pytest.approx(4.0)  # missed: >= 5


def test_time_shares_and_reduced_solvers():
    seconds = {"segments": 0.5, "projection": 0.01, "reduced_steps": 0.2, "other": 0.29}
    assert breakdown_seconds(BREAKDOWN).to_dict() == seconds
    assert time_shares(BREAKDOWN).to_dict() == {"segments": 50, "projection": 1, "reduced_steps": 20,
                                                "other": 29}
    snap, shares, online, per_step = reduced_findings(TABLE, DETAILS, SETTINGS)
    assert snap.values["speedup"] == pytest.approx(4.0) and snap.values["bound"] == pytest.approx(8.0)
    assert "segments 50%, projection 1%, reduced_steps 20%, other 29% (segments: 300" in shares.text
    assert online.values["repaid_after_runs"] == pytest.approx(0.5 / (5.0 - 0.02))
    assert per_step.values["ratio"] == pytest.approx(1.0)
    slow = TABLE.assign(wall_s=np.where(TABLE.solver == "reduced_global", 10.0, TABLE.wall_s))
    assert "never repaid" in reduced_findings(slow, DETAILS, SETTINGS)[2].text


def test_accuracy_findings_floor_claims():
    accuracy = accuracy_table(DETAILS, 1e-3)
    reference, floor, arithmetic, below = accuracy_findings(accuracy, SETTINGS)
    assert reference.values["extended_N"] == [50] and "at most 5.0e-05" in reference.text
    assert floor.values["falls"] == [(20, 50)] and "falling from N = 20 to 50" in floor.text
    assert floor.values["rise"] == pytest.approx(20.0)
    # At N = 50 the arithmetic is 75 % of the floor: "mostly the rounding of the data" does not hold.
    assert arithmetic.holds is False and arithmetic.values["share"] == pytest.approx(0.75)
    assert below.holds is True and "3e-11 (N = 20)" in below.text
    high = accuracy.assign(floor=[1e-12, 3e-11, 5e-2], floor_arithmetic_only=[1e-14, 4e-13, 1e-5])
    _, rising, mostly_data, above = accuracy_findings(high, SETTINGS)
    assert rising.values["falls"] == [] and mostly_data.holds is True and above.holds is False


def test_small_sizes_and_profile():
    (small,) = small_size_findings(TABLE, below=100)
    assert small.values["full"]["steps"] == [2000, 2000]
    assert small.values["full"]["slope"] == pytest.approx(1.0)
    assert small_size_findings(TABLE, below=50) == []  # a single size below n = 50
    profile = pd.DataFrame({"function": ["pkg/step.py:10(step)",
                                         "scipy/linalg/_decomp_cholesky.py:262(cholesky_banded)",
                                         "reducedbasis/flops.py:112(banded_factor)",
                                         "~:0(<built-in method a.b.gstrf>)"],
                            "calls": [1, 1, 5000, 1], "own_s": [0.5, 0.01, 0.001, 0.001],
                            "cumulative_s": [1.0, 0.01, 0.001, 0.001]})
    top, once = profile_findings(profile, steps=2000, N=50)
    assert top.text.startswith("Profile of one full run at N = 50 (2000 steps), most own time: "
                               "step.step (0.5 s")
    assert once.holds
    assert once.values["factorisation_calls"] == {"_decomp_cholesky.cholesky_banded": 1, "gstrf": 1}
    in_loop = profile.assign(calls=[1, 2000, 5000, 1])
    assert profile_findings(in_loop, steps=2000, N=50)[1].holds is False


# ----------------------------------------------------------- a real small run
@pytest.fixture(scope="module")
def quick_study():
    # Over 1 s (200 samples) instead of 2 s: every solver and finding of a real sweep (windows of
    # T = 0.4 s, BDF extrapolated above N = 2, the profile of a full run), at half the cost.
    settings = ScalingSettings(steps=(0.005, 0.0025, 0.00125, 0.001), reference_step=5e-4, max_m=12,
                               ivp_rtols=(1e-4, 3e-5), ivp_full_span_max_sections=2, repeats=1, samples=200)
    table, details = scaling_study([2, 3], settings)
    return table, details, settings


def test_real_quick_study(quick_study):
    table, details, settings = quick_study
    targets = evaluate_targets(table, (8, 12), settings.full_tol, settings.reduced_tol)
    profiles = time_profiles(table, settings)
    frequencies = frequency_table([2, 3])
    snapshots = table[(table.N == 3) & (table.solver == "reduced_snapshots")]
    assert profiles.N == 3 and profiles.m == int(snapshots.m.iloc[0])
    assert (frequencies.omega_max > frequencies.omega_1).all() and (frequencies.omega_1 > 0).all()
    findings = scaling_findings(table, targets, details, settings, elapsed=3.0, profile=profiles.full,
                                frequencies=frequencies)
    text = to_markdown(findings)
    assert text.startswith("**the sweep**") and "Sweep over N = 2, 3 (n up to 12) in 3 s" in text
    # The BDF row at N = 3 is extrapolated from one fully measured size (N = 2): no growth fit.
    assert table[table.solver == "full_solve_ivp"].extrapolated.tolist() == [False, True]
    assert np.isnan(bdf_step_growth(table))
    bdf = next(f for f in findings if f.topic == "solve_ivp" and f.text.startswith("BDF"))
    assert "growing like" not in bdf.text and "from N = 2" in bdf.text
    # Every target becomes one finding with the target's verdict.
    assert sum(f.topic == "targets" for f in findings) == len(targets)
    no_factorisation = next(f for f in findings if f.text.startswith("No factorisation"))
    assert no_factorisation.holds
    assert run_findings(table, details, settings, 3.0)[0].values["sizes"] == [2, 3]
    assert family_findings(frequencies)[0].values["largest_stiffness_ratio"] == pytest.approx(
        frequencies.stiffness_ratio.iloc[-1])
