"""The README's results block: written from the tables, and up to date with them."""

import subprocess
import sys

import pandas as pd
import pytest

from gallop.config import REPO_ROOT
from gallop.summary import END, START, _cheapest, rewrite_readme
from gallop.errors import InputError


def test_cheapest_gait_bands():
    speeds = [1.0, 1.1, 1.2, 1.3]
    cot = pd.DataFrame(dict(gait=["RGG"] * 4 + ["TG2"] * 4, speed=speeds * 2,
                            cot=[0.15, 0.16, 0.20, 0.21, 0.18, 0.17, 0.19, 0.20],
                            good=[True] * 7 + [False]))
    lines = _cheapest(cot)
    assert lines[2].startswith("| 1.0 to 1.1 | RGG | 0.1500 to 0.1600 | TG2 (+13.1%) | 2 |")
    assert lines[3].startswith("| 1.2 to 1.2 | TG2 | 0.1900 to 0.1900 | RGG (+5.3%) | 2 |")
    assert lines[4].startswith("| 1.3 to 1.3 | RGG | 0.2100 to 0.2100 | - | 1 |")  # TG2 failed verify


def test_rewrite_keeps_the_rest(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(f"# head\n\n{START}\nold\n{END}\n\ntail\n")
    assert rewrite_readme(readme, f"{START}\nnew\n{END}\n")
    assert readme.read_text() == f"# head\n\n{START}\nnew\n{END}\n\ntail\n"
    assert not rewrite_readme(readme, f"{START}\nnew\n{END}\n")
    readme.write_text("# no block\n")
    with pytest.raises(InputError, match="no results block"):
        rewrite_readme(readme, "x")


@pytest.mark.skipif(not (REPO_ROOT / "results" / "tables" / "cot.csv").is_file(),
                    reason="no committed tables")
def test_readme_results_are_the_committed_tables():
    """Every number of the README's results block comes from the committed tables."""
    proc = subprocess.run([sys.executable, "-m", "gallop", "summary", "--check"], cwd=REPO_ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_after_chains_lines(tmp_path):
    from gallop.summary import _after_chains

    assert _after_chains(tmp_path) == []
    pd.DataFrame(dict(gait=["RGG"] * 3, speed=[1.0, 1.0, 3.0], kind=["basin jump"] * 2 + ["chain end"],
                      cot_before=[0.22, 0.22, float("nan")], cot_after=[0.20, 0.21, 0.3],
                      kept=[True, False, True])).to_csv(tmp_path / "polish.csv", index=False)
    pd.DataFrame(dict(gait=["RGG", "TG2"], speed=[1.0, 6.0], cot=[0.2, 0.4], fine_cot=[0.196, 0.37],
                      change_percent=[-2.0, -7.5], fine_verified=[True, True])).to_csv(
        tmp_path / "mesh_check.csv", index=False)
    lines = _after_chains(tmp_path)
    assert "3 re-solves, 2 kept (1 basin jumps, median CoT change -9.1%; 1 chain-end points)" in lines[1]
    assert lines[-1].endswith("2 points, 2 verified, CoT change -7.5% to -2.0%; "
                              "not resolved within 3%: TG2 6.0 (-7.5%).")
