"""The global properties (``check/global_properties.py``) against their definitions on small nets, against the
contest's consensus, and their certificates against deliberately wrong ones."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnrd_formal.check import global_properties as gp
from pnrd_formal.check.explicit import Explorer
from pnrd_formal.check.graph import Graph
from pnrd_formal.check.graph_certificate import check_components
from pnrd_formal.check.formula import Fireable
from pnrd_formal.check.place_bounds import bound_cover, check_cover
from pnrd_formal.check.portfolio import Session
from pnrd_formal.petri.firing import fire_sequence
from pnrd_formal.petri.net import PetriNet
from pnrd_formal.pnml import read_pnml
from tests.test_check_ctl import DATA, INSTANCES, plain_graph
from tests.test_check_engines import make_net, nets, ref_enabled

LAW = settings(derandomize=True, max_examples=60, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SHORT = {"ReachabilityDeadlock": "RD", "QuasiLiveness": "QL", "StableMarking": "SM", "Liveness": "L",
         "OneSafe": "OS"}


def by_definition(net, name: str) -> bool:
    """The contest's definition, evaluated on a plain BFS of the whole graph."""
    states, succ = plain_graph(net)
    n = len(states)
    if name == "ReachabilityDeadlock":
        return any(not s for s in succ)
    if name == "OneSafe":
        return all(v <= 1 for m in states for v in m)
    if name == "StableMarking":
        return any(len({m[i] for m in states}) == 1 for i in range(len(net.places)))
    enabled = {t: {s for s in range(n) if ref_enabled(net, states[s], t)} for t in net.transitions}
    if name == "QuasiLiveness":
        return all(enabled[t] for t in net.transitions)
    # live: every state reaches a state enabling t
    for t in net.transitions:
        reach = set(enabled[t])
        changed = True
        while changed:
            changed = False
            for s in range(n):
                if s not in reach and any(x in reach for x in succ[s]):
                    reach.add(s)
                    changed = True
        if len(reach) < n:
            return False
    return True


@LAW
@given(st.data())
def test_global_properties_match_their_definitions(data):
    net = data.draw(nets())
    if plain_graph(net) is None:
        return
    for name in gp.EXAMINATIONS:
        r = gp.check_global(Session(net, max_states=400), name, timeout=30)
        want = by_definition(net, name)
        assert r.verdict.value == ("TRUE" if want else "FALSE"), (name, r)


@LAW
@given(st.data())
def test_without_the_whole_graph_the_answers_are_still_never_wrong(data):
    """A store of 3 markings: the walks, the siphon, the state equation and the per-part questions answer instead."""
    net = data.draw(nets())
    if plain_graph(net) is None:
        return
    for name in gp.EXAMINATIONS:
        r = gp.check_global(Session(net, max_states=3), name, timeout=1)
        if r.verdict.value != "UNKNOWN":
            assert r.verdict.value == ("TRUE" if by_definition(net, name) else "FALSE"), (name, r)


def test_first_changes_scan_the_packed_rows():
    """For every place, the first stored row (BFS order) that changes it: against a plain scan of the rows."""
    for net in (_cycle_then_sink(), PetriNet.from_arcs("count", ["a", "b"], ["t"], [("a", "t", 1), ("t", "b", 2)],
                                                        {"a": 3})):
        ex = Explorer(net)
        ex.exhaust()
        rows = [ex.marking(r) for r in range(ex.count)]
        want = [next((r for r, m in enumerate(rows) if m[i] != rows[0][i]), -1) for i in range(len(net.places))]
        assert ex.first_changes(float("inf")).tolist() == want


def test_dead_transitions_from_an_empty_siphon():
    """q and r are empty and feed each other: no transition can mark them first, so u (reading q) never fires."""
    net = PetriNet.from_arcs("siphon", ["p", "q", "r"], ["t", "u", "v"],
                             [("p", "t", 1), ("t", "p", 1), ("q", "u", 1), ("u", "r", 1), ("r", "v", 1),
                              ("v", "q", 1)], {"p": 1})
    siphon, dead = gp.empty_siphon(net)
    assert (siphon, dead) == (["q", "r"], ["u", "v"])
    assert gp.check_siphon(net, siphon, dead)[0]
    r = gp.check_global(Session(net, max_states=1), "QuasiLiveness", timeout=5)
    assert (r.verdict.value, r.method, r.evidence.certificate["never_fires"]) == ("FALSE", "structural", "u")
    # broken variants: a marked place, a set some transition fills from outside, a transition that does not read it
    assert "marked at the start" in gp.check_siphon(net.with_initial((1, 1, 0)), siphon, dead)[1]
    assert "puts a token" in gp.check_siphon(net, ["r"], ["v"])[1]
    assert "no input place" in gp.check_siphon(net, siphon, ["t"])[1]


@pytest.mark.parametrize("instance", INSTANCES)
def test_contest_global_properties_agree_with_the_consensus(instance):
    net = read_pnml(DATA / instance / "model.pnml")
    for name in gp.EXAMINATIONS:
        line = (DATA / "oracle" / f"{instance}-{SHORT[name]}.out").read_text().split("FORMULA")[1].split()
        r = gp.check_global(Session(net), name, timeout=30)
        assert r.verdict.value == line[1], (name, r)


def test_shortcuts_carry_their_reason():
    source = PetriNet.from_arcs("source", ["p", "q"], ["make", "take"], [("make", "p", 1), ("p", "take", 1)], {})
    r = gp.check_global(Session(source), "ReachabilityDeadlock", timeout=5)
    assert (r.verdict.value, r.method, r.evidence.certificate) == ("FALSE", "structural", {"always_enabled": "make"})
    r = gp.check_global(Session(source), "StableMarking", timeout=5)
    assert (r.verdict.value, r.method, r.evidence.certificate) == ("TRUE", "structural", {"stable_place": "q"})


def _cycle_then_sink() -> PetriNet:
    """a <-> b (t, u), then v takes b to c, where w loops: the bottom component {c} never enables t, u or v."""
    return PetriNet.from_arcs("sink", ["a", "b", "c"], ["t", "u", "v", "w"],
                              [("a", "t", 1), ("t", "b", 1), ("b", "u", 1), ("u", "a", 1), ("b", "v", 1),
                               ("v", "c", 1), ("c", "w", 1), ("w", "c", 1)], {"a": 1})


def test_liveness_from_the_bottom_components():
    r = gp.check_global(Session(_cycle_then_sink()), "Liveness", timeout=10)
    assert r.verdict.value == "FALSE" and r.evidence.certificate["not_live"] == "t"
    assert r.evidence.trace == ("t", "v")  # to the bottom component, replayed on the kernel
    ring = PetriNet.from_arcs("ring", ["a", "b"], ["t", "u"], [("a", "t", 1), ("t", "b", 1), ("b", "u", 1),
                                                             ("u", "a", 1)], {"a": 1})
    r = gp.check_global(Session(ring), "Liveness", timeout=10)
    assert r.verdict.value == "TRUE" and r.evidence.certificate["bottom_components"] == 1


def test_wrong_components_are_refused():
    g, _ = Graph.build(Explorer(_cycle_then_sink()), float("inf"))
    comp, k = g.components()
    assert k == 2 and check_components(g, comp, k)[0]
    assert not check_components(g, np.zeros(g.n, dtype=np.int64), 1)[0]  # one component: wrong count
    merged = comp.copy()
    merged[merged == merged[0]] = k  # renumbered only: still right
    assert check_components(g, merged, k)[0]
    moved = comp.copy()
    other = next(c for c in comp if c != comp[0])
    moved[0] = other  # the initial state moved into the other component: two blocks still, the wrong ones
    assert not check_components(g, moved, k)[0]


def test_tampered_semiflow_covers_are_refused():
    mutex = PetriNet.from_arcs("mutex", ["idle1", "cs1", "idle2", "cs2", "lock"], ["e1", "x1", "e2", "x2"],
                               [("idle1", "e1", 1), ("lock", "e1", 1), ("e1", "cs1", 1), ("cs1", "x1", 1),
                                ("x1", "idle1", 1), ("x1", "lock", 1), ("idle2", "e2", 1), ("lock", "e2", 1),
                                ("e2", "cs2", 1), ("cs2", "x2", 1), ("x2", "idle2", 1), ("x2", "lock", 1)],
                               {"idle1": 1, "idle2": 1, "lock": 1})
    cert = gp.one_safe_by_semiflows(mutex)
    assert cert is not None and check_cover(mutex, cert, 1)[0]
    r = gp.check_global(Session(mutex), "OneSafe", timeout=10)
    assert (r.verdict.value, r.method) == ("TRUE", "structural")
    not_flow = [dict(y) for y in cert]
    first = next(iter(not_flow[0]))
    not_flow[0][first] += 1  # no longer a semiflow: a transition filling that place increases y·m
    assert "increases y·m" in check_cover(mutex, not_flow, 1)[1]
    assert "not bounded" in check_cover(mutex, cert[1:], 1)[1]  # a place left uncovered
    negative = [{p: -c for p, c in y.items()} for y in cert]
    assert not check_cover(mutex, negative, 1)[0]
    # a cover whose total is 2: y·m0 < 2·y_p fails, the place may hold two tokens
    two = mutex.with_initial((1, 0, 1, 0, 2))
    assert not check_cover(two, cert, 1)[0]


def _leaky_cycle() -> PetriNet:
    """A token cycling a -> b -> a and a place c that only loses its token: no P-semiflow weighs c (it is not
    conserved), a sub-invariant does (y = c: no firing adds to it); never deadlocked."""
    return PetriNet.from_arcs("leaky", ["a", "b", "c", "d"], ["t", "u", "drop"],
                              [("a", "t", 1), ("t", "b", 1), ("b", "u", 1), ("u", "a", 1), ("c", "drop", 1),
                               ("d", "drop", 1), ("drop", "d", 1)], {"a": 1, "c": 1, "d": 1})


def test_sub_invariants_bound_places_that_leak():
    net = _leaky_cycle()
    assert gp.one_safe_by_semiflows(net) is None  # c is in no semiflow
    cover, why = bound_cover(net, 1, deadline=time.perf_counter() + 10)
    assert cover is not None and check_cover(net, cover, 1)[0], why
    run = gp._Run(Session(net, max_states=1), "ReachabilityDeadlock", time.perf_counter() + 30)
    got = run.deadlock_free_safe(cover)
    assert got is not None and got[0].value == "FALSE" and got[2].kind == "farkas"
    r = gp.check_global(Session(net, max_states=1), "OneSafe", timeout=10)
    assert (r.verdict.value, r.method) == ("TRUE", "structural")
    # broken variants: a vector a firing increases; a bound of 1 where two tokens fit
    assert "increases" in check_cover(net, [{"a": 1}], 1)[1]  # u adds to a
    two = net.with_initial((1, 2, 0, 1))
    assert bound_cover(two, 1, deadline=time.perf_counter() + 10)[0] is None
    assert not check_cover(two, cover, 1)[0]


@LAW
@given(st.data())
def test_sub_invariant_bounds_hold_in_every_reachable_marking(data):
    """Whatever bound_cover proves for k = 1 or 2, a plain BFS of the whole graph confirms; its certificate passes."""
    net = data.draw(nets())
    graph = plain_graph(net)
    if graph is None:
        return
    k = data.draw(st.integers(1, 2))
    cover, _ = bound_cover(net, k, deadline=time.perf_counter() + 10)
    if cover is not None:
        assert check_cover(net, cover, k)[0]
        assert all(v <= k for m in graph[0] for v in m)


def test_the_chase_finds_what_the_walks_missed(monkeypatch):
    """With no exploration and no walks, QuasiLiveness and StableMarking are answered by the best-first chase; a
    chase whose appended transition is not enabled where its witness ends is refused when the witnesses are fired."""
    from tests.check_helpers import mutex_net

    monkeypatch.setattr(gp._Run, "walks", lambda self, seconds: iter(()))
    net = mutex_net()
    r = gp.check_global(Session(net, max_states=1), "QuasiLiveness", timeout=20)
    assert r.verdict.value == "TRUE" and r.evidence.certificate["total"] == len(net.transitions)
    for t, tr in r.evidence.certificate["witnesses"].items():
        assert tr[-1] == t
        fire_sequence(net, net.initial, tr)  # raises if a step is not enabled
    r = gp.check_global(Session(net, max_states=1), "StableMarking", timeout=20)
    assert r.verdict.value == "FALSE" and r.evidence.certificate["total"] == len(net.places)
    run = gp._Run(Session(net, max_states=1), "QuasiLiveness", time.perf_counter() + 20)
    ex = run.explore(0.1)
    seen = gp._Witnesses(net, ex)
    first = net.transitions[0]
    wrong = next(j for j, t in enumerate(net.transitions) if t != first)
    run.chase({first: Fireable((first,))}, seen, 10, then={first: wrong})  # appends the wrong transition
    assert first in seen
    built = seen.build(time.perf_counter() + 10)
    assert isinstance(built, str) and built.startswith("walk 0:"), built


def test_a_transition_dead_after_a_firing_is_not_live():
    """The leaky cycle: once drop fires, c stays empty and drop never fires again; the answer names the siphon at
    the end of a replayed firing sequence. Broken variant: the same siphon is not empty at the start."""
    net = _leaky_cycle()
    r = gp.check_global(Session(net, max_states=2), "Liveness", timeout=10)
    assert (r.verdict.value, r.method) == ("FALSE", "structural"), r
    cert, trace = r.evidence.certificate, r.evidence.trace
    assert "drop" in trace and cert["never_fires_again"] == "drop" and "c" in cert["siphon"]
    after = tuple(fire_sequence(net, net.initial, trace))
    assert gp.check_siphon(net.with_initial(after), cert["siphon"], ["drop"])[0]
    assert "marked at the start" in gp.check_siphon(net, cert["siphon"], ["drop"])[1]


def test_a_witness_that_does_not_replay_is_not_an_answer():
    """A store whose parent pointer is corrupted: the witnesses are fired on the kernel, the step is refused."""
    ring = PetriNet.from_arcs("ring", ["a", "b", "c"], ["t", "u", "v"],
                              [("a", "t", 1), ("t", "b", 1), ("b", "u", 1), ("u", "c", 1), ("c", "v", 1),
                               ("v", "a", 1)], {"a": 1})
    session = Session(ring)
    ex = session.explorer()
    ex.exhaust()
    assert ex.count == 3
    ex.parent[2] = 0  # row 2 (c) claimed one firing from row 0 (a): no transition does that
    r = gp.check_global(session, "QuasiLiveness", timeout=5)
    assert r.verdict.value == "UNKNOWN" and "not one firing from its parent" in r.reason


def test_no_deadlock_in_a_safe_net_from_one_linear_system():
    """The mutex: safe by its semiflows, and the state equation refutes the deadlock's rows in one certificate."""
    import time

    from tests.check_helpers import mutex_net

    net = mutex_net()
    cover = gp.one_safe_by_semiflows(net)
    run = gp._Run(Session(net, max_states=1), "ReachabilityDeadlock", time.perf_counter() + 30)
    got = run.deadlock_free_safe(cover)
    assert got is not None and got[0].value == "FALSE" and got[2].kind == "farkas"
    # a net with a deadlock: the rows are reachable, nothing is claimed
    dead = PetriNet.from_arcs("stop", ["a", "b"], ["t"], [("a", "t", 1), ("t", "b", 1)], {"a": 1})
    run = gp._Run(Session(dead, max_states=1), "ReachabilityDeadlock", time.perf_counter() + 30)
    assert run.deadlock_free_safe(gp.one_safe_by_semiflows(dead)) is None and "relaxation" in run.reasons[-1]


def test_a_deep_deadlock_of_a_safe_net_by_the_guided_search():
    """Two tokens walk two chains in step (each transition takes both): E F deadlock multiplies out to 2^12 linear
    systems, the safe net's rows are one conjunction, and the best-first search towards them finds the end."""
    n = 12
    places = [f"{c}{i}" for i in range(n + 1) for c in "ab"]
    arcs = []
    for i in range(n):
        arcs += [(f"a{i}", f"t{i}", 1), (f"b{i}", f"t{i}", 1), (f"t{i}", f"a{i + 1}", 1), (f"t{i}", f"b{i + 1}", 1)]
    net = PetriNet.from_arcs("steps", places, [f"t{i}" for i in range(n)], arcs, {"a0": 1, "b0": 1})
    run = gp._Run(Session(net, max_states=1), "ReachabilityDeadlock", time.perf_counter() + 30)
    got = run.deadlock_by_search()
    assert got is not None and got[0].value == "TRUE" and len(got[2].trace) == n
    assert fire_sequence(net, net.initial, got[2].trace)[places.index(f"a{n}")] == 1


def test_a_marking_meeting_the_rows_but_not_dead_is_no_deadlock():
    """u is inhibited by a, so it has no row: the first marking meeting t1's row (a empty) enables u. The replay
    on the kernel refuses it, and nothing is claimed."""
    net = make_net(["a", "b", "c"], ["t1", "u"], [("a", "t1", 1), ("t1", "b", 1), ("b", "u", 1), ("u", "c", 1)],
                   {"a": 1}, inhibitors=[("a", "u", 1)])
    run = gp._Run(Session(net, max_states=1), "ReachabilityDeadlock", time.perf_counter() + 30)
    assert run.deadlock_by_search() is None and "not a deadlock" in run.reasons[-1]
