"""The 16 gallops as contact schedules. Pure data.

A gallop is (style, flights, lead): style T(ransverse) or R(otary); flights G0 (none),
GG (one gathered), GE (one extended), G2 (both); lead FR or FL (fore foot landing
first). With the stride starting at the lead fore foot's touchdown and, for FR-first,
H1, H2 = RR, RL (transverse) or RL, RR (rotary), the 8 domains are

    FR | FR+FL | FL | gathered flight or FL+H1 | H1 | H1+H2 | H2 | extended flight or H2+FR

FL-first gaits swap left and right. Event i ends domain i (the last one closes the
stride into domain 0).

Public names: GAIT_IDS, FR_FIRST_IDS, Gait, Event, get_gait, mirror_foot, twin_id,
touchdown_lags.
"""

from dataclasses import dataclass

from gallop.errors import GaitError

STYLES = {"T": "transverse", "R": "rotary"}
FLIGHTS = {"G0": "none", "GG": "gathered", "GE": "extended", "G2": "two"}
FR_FIRST_IDS = ("TG0", "RG0", "TGG", "RGG", "TGE", "RGE", "TG2", "RG2")
GAIT_IDS = FR_FIRST_IDS + tuple(g + "-FL" for g in FR_FIRST_IDS)
_SWAP = {"FR": "FL", "FL": "FR", "RR": "RL", "RL": "RR"}


def mirror_foot(foot):
    """The foot on the other side: FR <-> FL, RR <-> RL."""
    return _SWAP[foot]


def twin_id(gait_id):
    """The id of the mirror-image gait: TG0 <-> TG0-FL."""
    return gait_id.removesuffix("-FL") if gait_id.endswith("-FL") else gait_id + "-FL"


@dataclass(frozen=True)
class Event:
    """A contact event: `kind` 'touchdown' or 'liftoff' of `foot`."""

    kind: str
    foot: str


@dataclass(frozen=True)
class Gait:
    """One gallop's contact schedule.

    Attributes
    ----------
    id : str, e.g. 'RG2' or 'RG2-FL'
    style : 'T' or 'R'
    flights : 'G0', 'GG', 'GE' or 'G2'
    lead : 'FR' or 'FL'
    hind_lead : the hind foot landing first (H1 of the module docstring)
    stances : tuple of 8 frozensets, the feet in contact in each domain
    events : tuple of 8 Event, event i ends domain i
    """

    id: str
    style: str
    flights: str
    lead: str
    hind_lead: str
    stances: tuple
    events: tuple

    def domain_kind(self, d):
        """'single', 'double' or 'flight' (number of stance feet 1, 2, 0)."""
        return {0: "flight", 1: "single", 2: "double"}[len(self.stances[d])]

    @property
    def n_domains(self):
        return len(self.stances)


def _events(stances):
    events = []
    for d, now in enumerate(stances):
        nxt = stances[(d + 1) % len(stances)]
        landed, lifted = nxt - now, now - nxt
        if len(landed) + len(lifted) != 1:
            raise GaitError(f"domains {d} -> {d + 1} must differ by exactly one foot")
        events.append(Event("touchdown", *landed) if landed else Event("liftoff", *lifted))
    return tuple(events)


def _build(gait_id):
    base = gait_id.removesuffix("-FL")
    style, flights = base[0], base[1:]
    h1, h2 = ("RR", "RL") if style == "T" else ("RL", "RR")
    gathered = frozenset() if flights in ("GG", "G2") else frozenset({"FL", h1})
    extended = frozenset() if flights in ("GE", "G2") else frozenset({h2, "FR"})
    stances = [frozenset({"FR"}), frozenset({"FR", "FL"}), frozenset({"FL"}), gathered,
               frozenset({h1}), frozenset({h1, h2}), frozenset({h2}), extended]
    lead = "FL" if gait_id.endswith("-FL") else "FR"
    if lead == "FL":
        stances = [frozenset(mirror_foot(f) for f in s) for s in stances]
        h1 = mirror_foot(h1)
    stances = tuple(stances)
    return Gait(gait_id, style, flights, lead, h1, stances, _events(stances))


_REGISTRY = {g: _build(g) for g in GAIT_IDS}


def get_gait(gait_id):
    """The Gait of `gait_id`; GaitError naming the valid ids otherwise."""
    try:
        return _REGISTRY[gait_id]
    except (KeyError, TypeError):
        raise GaitError(f"unknown gait id '{gait_id}'; valid ids: {' '.join(GAIT_IDS)}") from None


def touchdown_lags(gait, durations):
    """Touchdown lags (s) in the fore and the hind pair, and the stride period (s).

    Each lag runs forward in time from the pair's first foot (the lead fore foot, H1)
    to the other. The lags keep the sign of the gait's class (gallop.metrics) only
    while each is under half a stride. `durations` (8,) may be symbolic (CasADi).
    """
    ends, total = [], 0
    for duration in durations:
        total = total + duration
        ends.append(total)
    touchdown = {ev.foot: e for e, ev in enumerate(gait.events) if ev.kind == "touchdown"}
    out = []
    for first in (gait.lead, gait.hind_lead):
        e0, e1 = touchdown[first], touchdown[_SWAP[first]]
        lag = ends[e1] - ends[e0]
        out.append(lag + total if e1 < e0 else lag)
    return out[0], out[1], total
