"""FE spot-check against the BIE: topology sequence and paired event times."""

from __future__ import annotations

from .topology import EVENT_KINDS


def _sequence(segs: list[dict], t_stop: float) -> list[str]:
    return [s["topology"] for s in segs if s["t_start"] <= t_stop]


def _pair(tb: list[float], tf: list[float]) -> list[tuple]:
    """Pair two lists of event times greedily by the smallest difference (an event one
    solver has and the other has not must not shift the pairing of the rest); the
    unpaired come back with None on the other side, everything in time order."""
    pairs, free_b, free_f = [], set(range(len(tb))), set(range(len(tf)))
    for _, i, j in sorted((abs(x - y), i, j) for i, x in enumerate(tb) for j, y in enumerate(tf)):
        if i in free_b and j in free_f:
            free_b.discard(i)
            free_f.discard(j)
            pairs.append((tb[i], tf[j]))
    pairs += [(tb[i], None) for i in free_b] + [(None, tf[j]) for j in free_f]
    return sorted(pairs, key=lambda p: p[0] if p[0] is not None else p[1])


def compare_fem(bie: dict, fem: dict) -> dict:
    """Topology sequence and event times of the FE against the BIE on the FE's window.

    Events of one kind are paired by :func:`_pair`; a pair agrees when
    ``|t_fe - t_bie|`` is at most one step of the coarser solver, ``max(dt_bie, dt_fe)``;
    an unpaired event disagrees.
    """
    t_stop = fem["t"][-1]
    seq_b, seq_f = _sequence(bie["segments"], t_stop), _sequence(fem["segments"], t_stop)
    step = max(bie["dt"], fem["dt"])
    pairs = []
    for kind in EVENT_KINDS:
        tb = [e[0] for e in bie["events"] if e[1] == kind and e[0] <= t_stop]
        tf = [e[0] for e in fem["events"] if e[1] == kind]
        pairs += [
            {
                "kind": kind,
                "t_bie": x,
                "t_fem": y,
                "agree": x is not None and y is not None and abs(x - y) <= step,
            }
            for x, y in _pair(tb, tf)
        ]
    pairs.sort(key=lambda e: e["t_bie"] if e["t_bie"] is not None else e["t_fem"])
    ok = seq_b == seq_f and all(e["agree"] for e in pairs)
    return {
        "sequence_bie": seq_b,
        "sequence_fem": seq_f,
        "sequence_agree": seq_b == seq_f,
        "events": pairs,
        "step": step,
        "agree": bool(ok),
        "t_end": t_stop,
    }
