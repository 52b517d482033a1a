"""FE spot-check against the BIE: topology sequence and paired event times."""

from __future__ import annotations

from .topology import EVENT_KINDS


def _sequence(segs: list[dict], t_stop: float, skip=()) -> list[str]:
    """Topologies in time order up to ``t_stop``, without the segments ``skip`` (and the
    repeat their removal leaves)."""
    out: list[str] = []
    for s in segs:
        if s["t_start"] <= t_stop and s not in skip and (not out or out[-1] != s["topology"]):
            out.append(s["topology"])
    return out


def transients(segs: list[dict], step: float, t_stop: float) -> list[dict]:
    """Inner segments that last less than ``step`` (the coarser solver's step): a solver
    with that step cannot see them.  Measured: a0 = 11.86, the BIE's inner disk left by a
    ring separation at t = 4.383 vanishes 0.009 later, and its disk-plus-ring level lasts
    one BIE step (1/60) against the FE's 0.02; the FE (like the BIE at dt = 0.02) goes from
    the disk to the annulus in one step."""
    return [
        s
        for s in segs[1:-1]
        if s["t_start"] <= t_stop and s["t_stop"] - s["t_start"] < step * (1 - 1e-9)
    ]


def _excused(t: float, short: list[dict], step: float) -> dict | None:
    """The transient an unpaired event at ``t`` belongs to (within one step of its start
    or its end), or None."""
    for s in short:
        if s["t_start"] - step <= t <= s["t_stop"] + step:
            return s
    return None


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
    ``|t_fe - t_bie|`` is at most one step of the coarser solver, ``max(dt_bie, dt_fe)``.
    A topology that one solver holds for less than that step (:func:`transients`) is left
    out of its sequence, and its unpaired events within one step of it are excused (marked
    ``unresolved``); any other unpaired event disagrees.
    """
    t_stop = fem["t"][-1]
    step = max(bie["dt"], fem["dt"])
    short_b = transients(bie["segments"], step, t_stop)
    short_f = transients(fem["segments"], step, t_stop)
    seq_b = _sequence(bie["segments"], t_stop, short_b)
    seq_f = _sequence(fem["segments"], t_stop, short_f)
    pairs = []
    for kind in EVENT_KINDS:
        tb = [e[0] for e in bie["events"] if e[1] == kind and e[0] <= t_stop]
        tf = [e[0] for e in fem["events"] if e[1] == kind]
        for x, y in _pair(tb, tf):
            e = {
                "kind": kind,
                "t_bie": x,
                "t_fem": y,
                "agree": x is not None and y is not None and abs(x - y) <= step,
            }
            if y is None:
                lone = _excused(x, short_b, step)
            else:
                lone = _excused(y, short_f, step) if x is None else None
            if lone is not None:
                e.update(agree=True, unresolved=lone["topology"])
            pairs.append(e)
    pairs.sort(key=lambda e: e["t_bie"] if e["t_bie"] is not None else e["t_fem"])
    ok = seq_b == seq_f and all(e["agree"] for e in pairs)
    return {
        "sequence_bie": seq_b,
        "sequence_fem": seq_f,
        "sequence_agree": seq_b == seq_f,
        "events": pairs,
        "transients": [
            {
                "solver": who,
                "topology": x["topology"],
                "t_start": x["t_start"],
                "duration": x["t_stop"] - x["t_start"],
            }
            for who, short in (("bie", short_b), ("fem", short_f))
            for x in short
        ],
        "step": step,
        "agree": bool(ok),
        "t_end": t_stop,
    }
