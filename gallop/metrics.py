"""Footfall metrics and gait classification, and torso ranges (CoT: gallop.quadrature).

Footfall: per foot (FR, FL, RR, RL) the touchdown and liftoff times as stride
fractions, the stride starting at FR touchdown.

    duty factor   d_t = (t_LO - t_TD) mod 1
    fore lag      d_f = t_TD(FL) - t_TD(FR), hind lag d_h = t_TD(RL) - t_TD(RR),
                  both wrapped to [-0.5, 0.5); same sign: transverse, opposite: rotary.
    fore-hind lag d_p = lag from the fore pair's mid-stance to the hind pair's
                  mid-stance, in [0, 1). A pair's stance is the union of its two feet's
                  stance intervals (they overlap in every gallop), of length L_f, L_h.

The study prints d_p as a difference of stance durations, which cannot separate the
flight classes; with the mid-stance lag the classes follow from two inequalities:
with D = (L_f + L_h) / 2, a gathered flight exists iff d_p > D (the fore pair lifts
before the hind pair lands) and an extended flight iff 1 - d_p > D.

Two independent classifiers: `classify_footfall` (the inequalities) and
`classify_sequence` (matching the cyclic sequence of stance sets to the gait library).

Public names: footfall_from_contacts, footfall_from_events, lags, classify_footfall,
classify_sequence, stance_sequence, torso_ranges.
"""

import numpy as np

from gallop.gaits import GAIT_IDS, get_gait
from gallop.robot import FEET


def _wrap(x):
    return (np.asarray(x) + 0.5) % 1.0 - 0.5


def footfall_from_events(gait, durations):
    """(4, 2) footfall of a gait with the given domain durations (s)."""
    ends = np.cumsum(durations)
    period = ends[-1]
    times = np.zeros((4, 2))
    for e, event in enumerate(gait.events):
        times[FEET.index(event.foot), 0 if event.kind == "touchdown" else 1] = ends[e] / period
    return (times - times[0, 0]) % 1.0


def footfall_from_contacts(t, contact):
    """(4, 2) footfall from node times `t` (N,) and stance flags `contact` (N, 4).

    A switch between consecutive nodes is placed at the later node's time (boundary
    nodes are stored twice, so the switch falls exactly on the event); the wrap from
    the last node to the first is an event at the stride's end.
    """
    t, contact = np.asarray(t, float), np.asarray(contact, bool)
    period = t[-1] - t[0]
    times = np.full((4, 2), np.nan)
    for j in range(4):
        c = np.append(contact[:, j], contact[0, j])
        tt = np.append(t, t[-1])
        for i in range(len(c) - 1):
            if c[i] != c[i + 1]:
                times[j, 0 if c[i + 1] else 1] = (tt[i + 1] - t[0]) / period
    if np.isnan(times).any():
        raise ValueError("every foot must land and lift once per stride")
    return (times - times[0, 0]) % 1.0


def lags(footfall):
    """Dict of d_t (4,), duty_factor (mean), d_f, d_h, d_p, pair stance D."""
    ff = np.asarray(footfall)
    duty = (ff[:, 1] - ff[:, 0]) % 1.0
    d_f = float(_wrap(ff[1, 0] - ff[0, 0]))
    d_h = float(_wrap(ff[3, 0] - ff[2, 0]))

    def pair(right, left, lag):
        first, second = (right, left) if lag >= 0 else (left, right)
        start = ff[first, 0]
        end = max(duty[first], (ff[second, 0] - start) % 1.0 + duty[second])
        return start, min(end, 1.0)

    s_f, L_f = pair(0, 1, d_f)
    s_h, L_h = pair(2, 3, d_h)
    d_p = float(((s_h + L_h / 2) - (s_f + L_f / 2)) % 1.0)
    return dict(d_t=duty, duty_factor=float(duty.mean()), d_f=d_f, d_h=d_h, d_p=d_p,
                pair_stance=float((L_f + L_h) / 2))


def classify_footfall(footfall):
    """Gait id from a footfall by the lag inequalities (see the module docstring)."""
    m = lags(footfall)
    style = "T" if np.sign(m["d_f"]) == np.sign(m["d_h"]) else "R"
    gathered = m["d_p"] > m["pair_stance"]
    extended = 1.0 - m["d_p"] > m["pair_stance"]
    flights = {(False, False): "G0", (True, False): "GG", (False, True): "GE",
               (True, True): "G2"}[(bool(gathered), bool(extended))]
    lead = "" if m["d_f"] > 0 else "-FL"
    return f"{style}{flights}{lead}"


def stance_sequence(contact):
    """Cyclic sequence of distinct stance sets from (N, 4) flags, merged repeats."""
    seq = []
    for row in np.asarray(contact, bool):
        s = frozenset(f for f, c in zip(FEET, row) if c)
        if not seq or seq[-1] != s:
            seq.append(s)
    if len(seq) > 1 and seq[0] == seq[-1]:
        seq.pop()
    return seq


def classify_sequence(contact):
    """Gait id whose 8 stance sets match the cyclic sequence of `contact`, or None."""
    seq = stance_sequence(contact)
    for gid in GAIT_IDS:
        ref = list(get_gait(gid).stances)
        if len(ref) == len(seq) and any(seq[k:] + seq[:k] == ref for k in range(len(seq))):
            return gid
    return None


def torso_ranges(q):
    """Peak-to-peak yaw, pitch, roll (deg) of the base over the stored nodes."""
    ang = np.degrees(np.asarray(q)[:, 3:6])
    return dict(zip(("yaw", "pitch", "roll"), np.ptp(ang, axis=0)))
