"""The best-first search: its witnesses replay, its dead ends are real, its limits hold (the laws against the plain
BFS of tests/test_check_engines.py, which also runs it beside every other method)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnrd_formal.check import best_first
from pnrd_formal.check.certificate import check_trace
from pnrd_formal.check.formula import BoolOp, Compare, IntConst, TokensCount, bind
from pnrd_formal.check.linear import NotLinear, dnf
from pnrd_formal.check.result import Reach
from pnrd_formal.petri.net import PetriNet

from tests.test_check_engines import formulas, nets, ref_holds, ref_reachable

LAW = settings(derandomize=True, max_examples=60, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _score(net, bound, m):
    arrays = best_first._Arrays(net, dnf(bound))
    return arrays.score(best_first._jit(), np.array(m, dtype=np.int64))


@LAW
@given(st.data())
def test_score_is_zero_exactly_where_the_target_holds(data):
    """The heuristic is 0 on a marking iff the target holds there (the linear form is exact), never 0 elsewhere."""
    net = data.draw(nets(True))
    f = data.draw(formulas(net))
    m = tuple(data.draw(st.integers(0, 4)) for _ in net.places)
    bound = bind(f.target, net)
    try:
        h = _score(net, bound, m)
    except NotLinear:
        return
    if not dnf(bound):
        return  # a target false everywhere: the search does not start
    assert (h == 0) == ref_holds(net, f.target, m), (h, m)


@LAW
@given(st.data())
def test_a_dead_end_is_a_marking_from_which_bfs_finds_no_target(data):
    """No relaxed plan (score -1) claims that nothing reachable from the marking meets the target: plain BFS agrees
    wherever it completes (the claim the search prunes by)."""
    net = data.draw(nets(True))
    f = data.draw(formulas(net))
    bound = bind(f.target, net)
    try:
        h = _score(net, bound, net.initial)
    except NotLinear:
        return
    if h < 0:
        found, _ = ref_reachable(net, f.target)
        assert not found


@LAW
@given(st.lists(st.integers(0, 1), min_size=1, max_size=40) | st.lists(st.integers(0, 70_000), min_size=1,
                                                                         max_size=40)
       | st.lists(st.integers(0, 2**62), min_size=1, max_size=5))
def test_pack_round_trips(values):
    m = np.array(values, dtype=np.int64)
    assert np.array_equal(best_first.unpack(best_first.pack(m), len(values)), m)
    # equal markings pack to equal keys (the seen table relies on it)
    assert best_first.pack(m.copy()) == best_first.pack(m)


def _chain(n: int) -> PetriNet:
    """A token moved along p0 -> p1 -> ... -> pn, with a dead-end branch at every step."""
    places = [f"p{i}" for i in range(n + 1)] + [f"x{i}" for i in range(n)]
    transitions = [f"t{i}" for i in range(n)] + [f"d{i}" for i in range(n)]
    arcs = []
    for i in range(n):
        arcs += [(f"p{i}", f"t{i}", 1), (f"t{i}", f"p{i + 1}", 1), (f"p{i}", f"d{i}", 1), (f"d{i}", f"x{i}", 1)]
    return PetriNet.from_arcs("chain", places, transitions, arcs, {"p0": 1})


def test_a_deep_witness_is_found_by_guidance_and_replayed():
    net = _chain(400)
    b = bind(Compare("ge", TokensCount(("p400",)), IntConst(1)), net)
    ans = best_first.search(net, b, deadline=time.perf_counter() + 30)
    assert ans.answer == Reach.REACHABLE and len(ans.evidence.trace) == 400
    assert check_trace(net, net.initial, ans.evidence.trace, b)[0]
    # the dead-end branches were scored -1 and never expanded
    assert ans.evidence.certificate["expanded"] <= 401


def test_a_marking_misread_gives_a_witness_the_replay_rejects(monkeypatch):
    """Broken variant: a search that reads its stored markings wrong reports nothing -- the replay on the kernel is
    what stands between the search and the answer."""
    net = _chain(5)
    b = bind(Compare("ge", TokensCount(("p5",)), IntConst(1)), net)
    real = best_first.unpack

    def misread(key, places):
        m = real(key, places).copy()
        m[net.place_index("p3")] = 1  # a token the net never put there
        return m

    monkeypatch.setattr(best_first, "unpack", misread)
    ans = best_first.search(net, b, deadline=time.perf_counter() + 10)
    assert ans.answer == Reach.UNKNOWN and "rejected on replay" in ans.reason


def test_unreachable_target_is_unknown_never_unreachable():
    net = _chain(6)
    both = BoolOp("and", (Compare("ge", TokensCount(("p6",)), IntConst(1)),
                          Compare("ge", TokensCount(("x0",)), IntConst(1))))
    ans = best_first.search(net, bind(both, net), deadline=time.perf_counter() + 10)
    assert ans.answer == Reach.UNKNOWN and "reachability only" in ans.reason


def _grid(k: int) -> PetriNet:
    """k independent counters, each moving k tokens between r_i and c_i ((k + 1)^k markings)."""
    places = [f"c{i}" for i in range(k)] + [f"r{i}" for i in range(k)]
    transitions = [f"up{i}" for i in range(k)] + [f"down{i}" for i in range(k)]
    arcs = []
    for i in range(k):
        arcs += [(f"r{i}", f"up{i}", 1), (f"up{i}", f"c{i}", 1), (f"c{i}", f"down{i}", 1), (f"down{i}", f"r{i}", 1)]
    return PetriNet.from_arcs("grid", places, transitions, arcs, {f"r{i}": k for i in range(k)})


@pytest.mark.parametrize("limit", ["time", "memory"])
def test_limits_hold(limit):
    net = _grid(9)  # 10^9 markings
    # every transition keeps the total at 81, which the relaxation cannot see: each marking scores >= 1, the search
    # runs on through 10^9 markings until a limit stops it
    target = Compare("ge", TokensCount(tuple(f"c{i}" for i in range(9)) + tuple(f"r{i}" for i in range(9))),
                     IntConst(82))
    b = bind(target, net)
    t0 = time.perf_counter()
    if limit == "time":
        ans = best_first.search(net, b, deadline=t0 + 1.0)
        assert ans.answer == Reach.UNKNOWN and ans.reason.startswith("time limit")
        assert time.perf_counter() - t0 < 1.0 + 0.5
    else:
        ans = best_first.search(net, b, deadline=t0 + 60, max_bytes=200_000)
        assert ans.answer == Reach.UNKNOWN and ans.reason.startswith("memory limit")


def test_the_clock_is_read_between_children_on_a_wide_net():
    """3,000 transitions enabled at every marking, each child scored over 12,000 arcs: one expansion takes far longer
    than the time left, so the deadline must be looked at between children (an overrun of seconds otherwise)."""
    n = 3000
    places = [f"idle{i}" for i in range(n)] + [f"busy{i}" for i in range(n)]
    arcs = []
    for i in range(n):
        arcs += [(f"idle{i}", f"go{i}", 1), (f"go{i}", f"busy{i}", 1), (f"busy{i}", f"back{i}", 1),
                 (f"back{i}", f"idle{i}", 1)]
    net = PetriNet.from_arcs("wide", places, [f"go{i}" for i in range(n)] + [f"back{i}" for i in range(n)], arcs,
                             {f"idle{i}": 1 for i in range(n)})
    # more busy processes than there are: the relaxation cannot see it, so no marking scores 0
    b = bind(Compare("ge", TokensCount(tuple(f"busy{i}" for i in range(n))), IntConst(n + 1)), net)
    best_first.warm()
    t0 = time.perf_counter()
    ans = best_first.search(net, b, deadline=t0 + 0.5)
    assert ans.answer == Reach.UNKNOWN and ans.reason.startswith("time limit")
    assert time.perf_counter() - t0 < 0.5 + 0.5


def test_the_visitor_sees_each_expanded_marking_with_its_path():
    """Every marking shown to the visitor is the one its path reaches on the kernel, with the transitions enabled
    there; a true return stops the search (UNKNOWN, never a witness)."""
    from pnrd_formal.petri.firing import enabled_indices, fire_sequence

    net = PetriNet.from_arcs("chain", ["a", "b", "c", "d"], ["t", "u", "v"],
                             [("a", "t", 1), ("t", "b", 1), ("b", "u", 1), ("u", "c", 1), ("c", "v", 1), ("v", "d", 1)],
                             {"a": 2})
    seen = []

    def visit(m, moves, path):
        trace = tuple(net.transitions[j] for j in path())
        assert tuple(fire_sequence(net, net.initial, trace)) == tuple(int(v) for v in m)
        assert sorted(moves.tolist()) == sorted(enabled_indices(net, tuple(int(v) for v in m)))
        seen.append(trace)
        return len(seen) == 3

    target = bind(Compare("ge", TokensCount(("d",)), IntConst(2)), net)
    ans = best_first.search(net, target, deadline=time.perf_counter() + 10, visit=visit)
    assert ans.answer == Reach.UNKNOWN and "stopped by the caller" in ans.reason and len(seen) == 3
    assert best_first.search(net, target, deadline=time.perf_counter() + 10).answer == Reach.REACHABLE
