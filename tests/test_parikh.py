"""The Parikh realisation (``check/parikh.py``): integer solutions of the state equation fired in order, every
witness replayed, a solution the net cannot fire never an answer (and the law against plain BFS in
tests/test_check_engines.py)."""

from __future__ import annotations

import time

import numpy as np

from pnrd_formal.check import parikh
from pnrd_formal.check.certificate import check_trace
from pnrd_formal.check.formula import Compare, IntConst, TokensCount, UpperBound, bind
from pnrd_formal.check.portfolio import Session
from pnrd_formal.check.properties import Property
from pnrd_formal.check.result import Reach
from pnrd_formal.petri.net import PetriNet


def _pipeline(n: int) -> PetriNet:
    """n tokens go a -> b -> c, one firing each step; c holds n only after 2n firings."""
    return PetriNet.from_arcs("pipeline", ["a", "b", "c"], ["t1", "t2"],
                              [("a", "t1", 1), ("t1", "b", 1), ("b", "t2", 1), ("t2", "c", 1)], {"a": n})


def _at_least(net, place: str, k: int):
    return bind(Compare("ge", TokensCount((place,)), IntConst(k)), net)


def test_a_deep_bound_is_reached_by_realising_the_counts():
    net = _pipeline(3000)
    target = _at_least(net, "c", 3000)
    ans = parikh.prove(net, target, deadline=time.perf_counter() + 30)
    assert ans.answer == Reach.REACHABLE and len(ans.evidence.trace) == 6000
    assert check_trace(net, net.initial, ans.evidence.trace, target)[0]


def test_a_solution_the_net_cannot_fire_is_not_a_witness():
    """t needs a token in p to put one back and add one to q: x_t = 1 solves the state equation from the empty p,
    but t is never enabled; the realisation is stuck and the answer UNKNOWN."""
    net = PetriNet.from_arcs("spurious", ["p", "q"], ["t"], [("p", "t", 1), ("t", "p", 1), ("t", "q", 1)], {})
    ans = parikh.prove(net, _at_least(net, "q", 1), deadline=time.perf_counter() + 10)
    assert ans.answer == Reach.UNKNOWN and "stuck" in ans.reason
    # broken variant: a realisation that ignores the enabling rule would fire it; the kernel's replay refuses that
    assert not check_trace(net, net.initial, ("t",), _at_least(net, "q", 1))[0]


def test_an_unreachable_target_is_never_claimed():
    net = _pipeline(5)
    ans = parikh.prove(net, _at_least(net, "c", 6), deadline=time.perf_counter() + 10)
    assert ans.answer == Reach.UNKNOWN and "infeasible" in ans.reason


def test_realise_follows_the_enabling_rule_in_each_order():
    net = _pipeline(4)
    for seed in range(4):
        got = parikh.realise(net, np.array([4, 4]), deadline=time.perf_counter() + 10, seed=seed)
        assert isinstance(got, list) and sorted(got) == [0] * 4 + [1] * 4
        assert check_trace(net, net.initial, tuple(net.transitions[j] for j in got), _at_least(net, "c", 4))[0]
    assert "time limit" in parikh.realise(net, np.array([4, 4]), deadline=time.perf_counter() - 1)


def test_upper_bounds_of_thousands_of_tokens_are_exact():
    """The bound of c in a pipeline of 5,000 tokens: the LP proves 5,000, the Parikh realisation reaches it."""
    from pnrd_formal.check.portfolio import check_property

    net = _pipeline(5000)
    r = check_property(Session(net, max_states=10), Property("ub", UpperBound(("c",))), timeout=30)
    assert r.verdict.value == "VALUE" and r.value == 5000 and "parikh" in r.method, r
