"""After the chains: basin jumps re-solved from both neighbours, chain ends retried, and
the mesh check, on real test-grid solves (the 2.0 m/s seed of tests/test_solve.py)."""

import shutil

import numpy as np
import pytest

from gallop import polish
from gallop.config import REPO_ROOT, load_config, merge
from gallop.gaits import get_gait
from gallop.polish import StoredSweep, basin_jumps, polish_gait
from gallop.provenance import provenance
from gallop.report import verify_report
from gallop.solve import SolveResult
from gallop.storage import read_solution
from gallop.study import solve_point

TEST_CONFIG = REPO_ROOT / "config" / "test.yaml"


def test_basin_jumps():
    speeds = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]
    cot = [0.20, 0.21, 0.25, 0.22, 0.30, 0.23]
    good = [True, True, True, True, False, True]
    # 1.2 is 14% above the line through 1.1 and 1.3; 1.3's neighbours are 1.2 and 1.5
    # (1.4 failed), and its line 0.24 lies above it
    assert basin_jumps(speeds, cot, good, gap_max=0.35) == [2]
    assert basin_jumps(speeds, cot, good, gap_max=0.35, threshold=0.2) == []
    assert basin_jumps(speeds, [0.2, 0.2, 0.2, 0.2, 0.3, 0.2], [True] * 6, gap_max=0.35) == [4]
    assert basin_jumps(speeds, [0.2, 0.2, 0.2, 0.2, 0.2, 0.5], [True] * 6, gap_max=0.35) == []  # an end
    # neighbours farther than gap_max do not make a line
    assert basin_jumps([1.0, 1.5, 2.0], [0.2, 0.3, 0.2], [True] * 3, gap_max=0.35) == []


@pytest.fixture(scope="module")
def chain(solved, tmp_path_factory):
    """RG2's test-grid sweep 1.9, 2.0, 2.1 m/s with verify reports, as the workflow lays it out."""
    root = tmp_path_factory.mktemp("sweep")
    solutions, reports = root / "solutions" / "RG2", root / "verify" / "RG2"
    solutions.mkdir(parents=True)
    reports.mkdir(parents=True)
    shutil.copy(solved, solutions / "v2.00.h5")
    config = load_config(TEST_CONFIG)
    for speed in (1.9, 2.1):
        solve_point(config, get_gait("RG2"), speed, solutions / f"v{speed:.2f}.h5",
                    str(solutions / "v2.00.h5"), provenance(config))
    for speed in (1.9, 2.0, 2.1):
        text, _ = verify_report(solutions / f"v{speed:.2f}.h5")
        (reports / f"v{speed:.2f}.txt").write_text(text + "\n")
    return config, solutions, reports


def test_polish_re_solves_from_both_neighbours(chain, tmp_path):
    """With a threshold below zero the middle point counts as a jump: it is re-solved
    from 1.9 and from 2.1, and a re-solve replaces it only when verified and lower."""
    config, solutions, reports = chain
    work = tmp_path / "solutions" / "RG2"
    shutil.copytree(solutions, work)
    shutil.copytree(reports, tmp_path / "verify" / "RG2")
    before = read_solution(work / "v2.00.h5")["attrs"]["cot"]
    table = polish_gait(config, get_gait("RG2"), [1.9, 2.0, 2.1], 2.0, work, tmp_path / "verify" / "RG2",
                        provenance(config), basin_threshold=-1.0, rounds=1, retry_chain_ends=False)
    assert list(table.speed) == [2.0, 2.0] and set(table.kind) == {"basin jump"}
    assert [s.split("/")[-1] for s in table.start] == ["v1.90.h5", "v2.10.h5"]
    after = read_solution(work / "v2.00.h5")
    if table.kept.any():
        best = table[table.kept].iloc[-1]
        assert after["attrs"]["cot"] == pytest.approx(best.cot_after) and best.cot_after < before
        assert after["attrs"]["warm_start"] == best.start
        report = (tmp_path / "verify" / "RG2" / "v2.00.txt").read_text()
        assert report.strip().splitlines()[-1].startswith(f"PASS {work / 'v2.00.h5'}")
    else:
        assert after["attrs"]["cot"] == before
    assert not list(work.glob(".polish-*"))  # the attempts' files are gone


def test_chain_end_retry_continues_outward(chain, tmp_path, monkeypatch):
    """An up chain ending at 2.0 (2.1 failed) where no new limit binds: 2.1 is solved
    cold (and, failing, ends the retry); the down chain, at the sweep's end, is left alone."""
    config, solutions, reports = chain
    work = tmp_path / "solutions" / "RG2"
    shutil.copytree(solutions, work)
    shutil.copytree(reports, tmp_path / "verify" / "RG2")
    report = tmp_path / "verify" / "RG2" / "v2.10.txt"
    report.write_text(report.read_text().replace("PASS", "FAIL"))  # as if 2.1 had failed
    calls = []

    def attempt(config, gait, speed, start, provenance, workdir):
        calls.append((speed, start))
        return SolveResult(False, "Maximum_Iterations_Exceeded", 5, 1.0, np.zeros(1),
                                  np.zeros(1), np.zeros(1), 0.5), work / "none.h5"

    monkeypatch.setattr(polish, "_attempt", attempt)
    monkeypatch.setattr(polish, "_new_limit_at_end", lambda config, sweep, i, seed: False)
    table = polish_gait(config, get_gait("RG2"), [1.9, 2.0, 2.1], 2.0, work, report.parent,
                        provenance(config), rounds=1)
    assert calls == [(2.1, "cold")]
    assert list(table.kind) == ["chain end"] and not table.kept.any()


def test_mesh_check_on_the_doubled_grid(chain, tmp_path):
    from gallop.mesh import mesh_check, mesh_speeds

    config, solutions, reports = chain
    sweep = StoredSweep("RG2", [1.9, 2.0, 2.1], solutions, reports)
    assert mesh_speeds(sweep.speeds, sweep.good, 2.0) == (2.0, 2.1)
    short = merge(config, {"solver": {"max_iter_regrid": 40}})  # the plumbing, not convergence
    table = mesh_check(short, get_gait("RG2"), [(2.0, solutions / "v2.00.h5")], tmp_path)
    row = table.iloc[0]
    fine = read_solution(tmp_path / "v2.00.h5")
    assert list(fine["attrs"]["intervals"]) == [8, 4] * 4
    assert row.fine_cot == pytest.approx(fine["attrs"]["cot"])
    assert row.change_percent == pytest.approx(100 * (row.fine_cot - row.cot) / row.cot)
    assert row.fine_verified == (row.fine_status == "Solve_Succeeded")
    assert fine["attrs"]["iterations"] <= 40 or row.fine_status == "Solve_Succeeded"
    assert fine["attrs"]["provenance"]["config_hash"] != read_solution(
        solutions / "v2.00.h5")["attrs"]["provenance"]["config_hash"]
