"""Gait library and footfall classification over all 16 gallops."""

import numpy as np
import pytest

from gallop.errors import GaitError
from gallop.gaits import FR_FIRST_IDS, GAIT_IDS, get_gait, touchdown_lags
from gallop.guess import guess_durations
from gallop.metrics import (classify_footfall, classify_sequence, footfall_from_contacts,
                            footfall_from_events, lags)
from gallop.robot import FEET


def test_sixteen_gaits_with_eight_events():
    assert len(GAIT_IDS) == 16
    for gid in GAIT_IDS:
        gait = get_gait(gid)
        kinds = [e.kind for e in gait.events]
        assert kinds.count("touchdown") == 4 and kinds.count("liftoff") == 4
        assert sorted(e.foot for e in gait.events if e.kind == "touchdown") == sorted(FEET)


@pytest.mark.parametrize("gid", GAIT_IDS)
def test_domain_sequence_matches_spec(gid):
    gait = get_gait(gid)
    style, flights = gid[0], gid[1:3]
    lead, other = ("FR", "FL") if gait.lead == "FR" else ("FL", "FR")
    n_flight = sum(len(s) == 0 for s in gait.stances)
    assert n_flight == {"G0": 0, "GG": 1, "GE": 1, "G2": 2}[flights]
    assert gait.stances[0] == {lead} and gait.stances[1] == {lead, other}
    h1 = next(iter(gait.stances[4]))
    same_side = h1[1] == lead[1]
    assert same_side == (style == "T")  # transverse: hind sequence starts on the lead's side
    if flights in ("GG", "G2"):
        assert gait.stances[3] == frozenset()
    if flights in ("GE", "G2"):
        assert gait.stances[7] == frozenset()


@pytest.mark.parametrize("gid", GAIT_IDS)
@pytest.mark.parametrize("single", [0.12, 0.16, 0.2])
def test_classifiers_agree_on_synthetic_footfalls(gid, single):
    gait = get_gait(gid)
    durations = guess_durations(gait, 0.4, single)
    ff = footfall_from_events(gait, durations)
    assert ff[0, 0] == 0.0
    assert classify_footfall(ff) == gid
    # the same pattern as stored nodes: 3 nodes per domain, boundaries twice
    t, contact = [], []
    start = 0.0
    for d, T in enumerate(durations):
        t += list(start + np.linspace(0, T, 3))
        contact += [[f in gait.stances[d] for f in FEET]] * 3
        start += T
    assert classify_sequence(np.array(contact)) == gid
    ff_nodes = footfall_from_contacts(np.array(t), np.array(contact))
    np.testing.assert_allclose(ff_nodes, ff, atol=1e-12)
    assert classify_footfall(ff_nodes) == gid


def test_lags_of_a_known_pattern():
    # FR lands at 0, FL at 0.1, RR at 0.5, RL at 0.6; all duty 0.2: transverse, two flights
    ff = np.array([[0.0, 0.2], [0.1, 0.3], [0.5, 0.7], [0.6, 0.8]])
    m = lags(ff)
    assert m["d_f"] == pytest.approx(0.1) and m["d_h"] == pytest.approx(0.1)
    assert m["d_p"] == pytest.approx(0.5) and m["pair_stance"] == pytest.approx(0.3)
    assert classify_footfall(ff) == "TG2"
    ff_rotary = ff[[0, 1, 3, 2]]  # RL lands before RR
    assert classify_footfall(ff_rotary) == "RG2"


def test_swapped_contacts_break_the_sequence():
    gait = get_gait("TG2")
    contact = np.array([[f in s for f in FEET] for s in gait.stances])
    swapped = contact[:, [1, 0, 2, 3]]
    assert classify_sequence(swapped) != "TG2"


def test_unknown_gait_id_names_the_valid_ones():
    with pytest.raises(GaitError, match="unknown gait id 'XG3'.*TG0"):
        get_gait("XG3")


def test_fr_first_ids():
    assert set(FR_FIRST_IDS) == {g for g in GAIT_IDS if not g.endswith("-FL")}


@pytest.mark.parametrize("gid", GAIT_IDS)
def test_lags_under_half_a_stride_are_exactly_the_claimed_class(gid):
    # the NLP constrains touchdown_lags (transcription: footfall_lags); the classifier
    # must agree with it both ways, on timings inside and outside the class
    gait = get_gait(gid)
    rng = np.random.default_rng(1)
    seen = set()
    for _ in range(400):
        durations = rng.uniform(0.03, 0.3, 8)
        durations[rng.integers(8)] *= rng.choice([1.0, 10.0])  # one long domain: lags can pass T/2
        fore, hind, period = touchdown_lags(gait, durations)
        assert period == pytest.approx(durations.sum())
        inside = fore < period / 2 and hind < period / 2
        assert (classify_footfall(footfall_from_events(gait, durations)) == gid) == inside
        seen.add(inside)
    assert seen == {True, False}
