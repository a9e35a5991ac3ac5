"""Feasible-range table: converged points, and of them the ones verify passed."""

import pandas as pd

from gallop.aggregate import feasible_ranges


def _table():
    return pd.DataFrame(dict(gait=["RGG"] * 4 + ["TGG"] * 2, speed=[0.6, 0.9, 2.0, 3.0, 2.0, 6.6],
                             success=[True, True, True, False, True, False],
                             cot=[0.15, 0.17, 0.21, 0.30, 0.19, 0.50]))


def test_converged_range_ignores_failed_solves():
    out = feasible_ranges(_table()).set_index("gait")
    assert out.loc["RGG", "attempted"] == 4 and out.loc["RGG", "converged"] == 3
    assert (out.loc["RGG", "min_speed"], out.loc["RGG", "max_speed"]) == (0.6, 2.0)
    assert out.loc["TGG", "min_cot"] == 0.19
    assert "verified" not in out


def test_verified_range_drops_points_that_fail_a_check():
    # RGG at 0.6 converged but fails the gait-class check; 3.0 failed to converge and
    # its passing report must not count; TGG has no report at all
    checks = pd.DataFrame(dict(gait=["RGG"] * 4, speed=[0.6, 0.9, 2.0, 3.0],
                               passed=[False, True, True, True], failed_checks=["gait class", "", "", ""]))
    out = feasible_ranges(_table(), checks).set_index("gait")
    assert out.loc["RGG", "converged"] == 3 and out.loc["RGG", "verified"] == 2
    assert (out.loc["RGG", "min_speed_verified"], out.loc["RGG", "max_speed_verified"]) == (0.9, 2.0)
    assert out.loc["TGG", "verified"] == 0
