"""Every method of the checker against a plain BFS: same verdict or UNKNOWN, never the opposite.

The reference here is written apart from the checker: a Python BFS over the kernel's arcs
(``net.inputs/outputs/inhibitors``) and a direct recursive evaluation of the formula.
"""

from __future__ import annotations

import time
from collections import deque

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from pnrd_formal.check import best_first, bmc, explicit, induction, parikh, state_equation, walk
from pnrd_formal.check.certificate import check_farkas, check_trace
from pnrd_formal.check.formula import (
    BoolOp, Compare, Const, Deadlock, Fireable, Formula, IntConst, IntOp, Not, Quantifier, TokensCount, bind,
)
from pnrd_formal.check.portfolio import Session, check_property
from pnrd_formal.check.properties import Property
from pnrd_formal.check.result import Reach, Verdict
from pnrd_formal.petri.net import PetriNet

def within(seconds: float) -> float:
    """A deadline ``seconds`` from now (the methods' interface takes perf_counter instants)."""
    return time.perf_counter() + seconds


HAS_INHIBITORS = "inhibitors" in PetriNet.from_arcs.__code__.co_varnames


def make_net(places, transitions, arcs, initial, inhibitors=()):
    if inhibitors:
        return PetriNet.from_arcs("n", places, transitions, arcs, initial, inhibitors=inhibitors)
    return PetriNet.from_arcs("n", places, transitions, arcs, initial)


# -- the independent reference ------------------------------------------------------------


def _arcs(net, t):
    inh = net.inhibitors(t) if hasattr(net, "inhibitors") else {}
    return net.inputs(t), net.outputs(t), inh


def ref_enabled(net, m, t):
    pre, _, inh = _arcs(net, t)
    return all(m[net.places.index(p)] >= w for p, w in pre.items()) and all(
        m[net.places.index(p)] < w for p, w in inh.items())


def ref_fire(net, m, t):
    pre, post, _ = _arcs(net, t)
    out = list(m)
    for p, w in pre.items():
        out[net.places.index(p)] -= w
    for p, w in post.items():
        out[net.places.index(p)] += w
    return tuple(out)


def ref_value(net, e, m):
    if isinstance(e, IntConst):
        return e.value
    if isinstance(e, TokensCount):
        return sum(m[net.places.index(p)] for p in e.places)
    vals = [ref_value(net, a, m) for a in e.args]
    if e.op == "sum":
        return sum(vals)
    if e.op == "product":
        r = 1
        for v in vals:
            r *= v
        return r
    return vals[0] - sum(vals[1:])


def ref_holds(net, f, m):
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Deadlock):
        return not any(ref_enabled(net, m, t) for t in net.transitions)
    if isinstance(f, Fireable):
        return any(ref_enabled(net, m, t) for t in f.transitions)
    if isinstance(f, Compare):
        a, b = ref_value(net, f.left, m), ref_value(net, f.right, m)
        return {"le": a <= b, "lt": a < b, "ge": a >= b, "gt": a > b, "eq": a == b, "ne": a != b}[f.op]
    if isinstance(f, Not):
        return not ref_holds(net, f.arg, m)
    vals = [ref_holds(net, g, m) for g in f.args]
    return all(vals) if f.op == "and" else any(vals)


def ref_reachable(net, target, limit=400):
    """(found, complete) by plain BFS."""
    seen = {net.initial}
    queue = deque([net.initial])
    while queue:
        m = queue.popleft()
        if ref_holds(net, target, m):
            return True, True
        for t in net.transitions:
            if ref_enabled(net, m, t):
                n = ref_fire(net, m, t)
                if n not in seen:
                    if len(seen) >= limit:
                        return False, False
                    seen.add(n)
                    queue.append(n)
    return False, True


# -- random nets and formulas -------------------------------------------------------------

PLACES = ("p0", "p1", "p2", "p3")
TRANS = ("t0", "t1", "t2", "t3")


@st.composite
def nets(draw, inhibitors=False):
    np_, nt = draw(st.integers(1, 4)), draw(st.integers(1, 4))
    places, transitions = PLACES[:np_], TRANS[:nt]
    arcs = []
    for t in transitions:
        for p in places:
            if draw(st.integers(0, 3)) == 0:
                arcs.append((p, t, draw(st.integers(1, 2))))
            if draw(st.integers(0, 3)) == 0:
                arcs.append((t, p, draw(st.integers(1, 2))))
    inh = []
    if inhibitors:
        for t in transitions:
            for p in places:
                if draw(st.integers(0, 4)) == 0:
                    inh.append((p, t, draw(st.integers(1, 3))))
    initial = {p: draw(st.integers(0, 3)) for p in places}
    return make_net(places, transitions, arcs, initial, tuple(inh))


@st.composite
def formulas(draw, net):
    ps = st.lists(st.sampled_from(net.places), min_size=1, max_size=2).map(tuple)
    ts = st.lists(st.sampled_from(net.transitions), min_size=1, max_size=2).map(tuple)
    term = st.one_of(st.builds(IntConst, st.integers(0, 5)), st.builds(TokensCount, ps))
    ints = st.one_of(term, st.builds(IntOp, st.sampled_from(("sum", "difference", "product")),
                                     st.tuples(term, term)))
    leaf = st.one_of(st.builds(Compare, st.sampled_from(("le", "lt", "ge", "gt", "eq", "ne")), ints, term),
                     st.builds(Fireable, ts), st.just(Deadlock()), st.builds(Const, st.booleans()))
    body = draw(st.recursive(leaf, lambda inner: st.one_of(
        st.builds(Not, inner), st.builds(BoolOp, st.sampled_from(("and", "or")),
                                         st.lists(inner, min_size=1, max_size=2).map(tuple))), max_leaves=4))
    return Formula(draw(st.sampled_from(list(Quantifier))), body)


def agree(net, formula, answer):
    """An engine's answer must never contradict the reference."""
    found, complete = ref_reachable(net, formula.target)
    if answer.answer == Reach.REACHABLE:
        assert found or not complete, f"claimed reachable, BFS says no: {answer}"
        ok, why = check_trace(net, net.initial, answer.evidence.trace, bind(formula.target, net))
        assert ok, why
    elif answer.answer == Reach.UNREACHABLE:
        assert not found, f"claimed unreachable, BFS found it: {answer}"
    return found, complete


LAW = settings(derandomize=True, max_examples=40, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _law(engine, inhibitors, seen):
    @LAW
    @given(st.data())
    def law(data):
        net = data.draw(nets(inhibitors))
        f = data.draw(formulas(net))
        ans = engine(net, bind(f.target, net))
        agree(net, f, ans)
        seen.append(ans.answer)
    return law


ENGINES = {
    "explicit": lambda net, b: explicit.search(net, b, timeout=120, max_states=5000),
    "state-equation": lambda net, b: state_equation.prove(net, b, deadline=within(5)),
    "bmc": lambda net, b: bmc.prove(net, b, deadline=within(5), max_depth=6),
    "induction": lambda net, b: induction.prove(net, b, deadline=within(3)),
    "walk": lambda net, b: walk.search(net, b, timeout=120, length=60, max_walks=30),
    "best-first": lambda net, b: best_first.search(net, b, deadline=within(10), max_bytes=1 << 20),
    "parikh": lambda net, b: parikh.prove(net, b, deadline=within(10)),
}


@pytest.mark.parametrize("inhibitors", [False, pytest.param(True, marks=pytest.mark.skipif(
    not HAS_INHIBITORS, reason="kernel without inhibitor arcs"))])
@pytest.mark.parametrize("name", sorted(ENGINES))
def test_method_never_contradicts_bfs(name, inhibitors):
    seen: list[Reach] = []
    _law(ENGINES[name], inhibitors, seen)()
    # the law must not hold vacuously: every method settles some of the cases
    assert sum(a != Reach.UNKNOWN for a in seen) >= len(seen) // 5, seen


@LAW
@given(st.data())
def test_explicit_decides_every_bounded_case(data):
    """On a net whose reachability set the BFS exhausts, the explicit engine answers, and rightly."""
    net = data.draw(nets(HAS_INHIBITORS))
    f = data.draw(formulas(net))
    found, complete = ref_reachable(net, f.target)
    assume(complete)
    ans = explicit.search(net, bind(f.target, net), timeout=120)
    assert ans.answer == (Reach.REACHABLE if found else Reach.UNREACHABLE)


@settings(derandomize=True, max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_portfolio_verdict_matches_bfs(data):
    net = data.draw(nets(HAS_INHIBITORS))
    f = data.draw(formulas(net))
    found, complete = ref_reachable(net, f.target)
    r = check_property(Session(net, max_states=5000), Property("x", f), timeout=60)
    if r.verdict != Verdict.UNKNOWN:
        assert (r.verdict == Verdict.TRUE) == f.verdict_if_reachable(found) or (not complete and not found)
    if complete:
        assert r.verdict != Verdict.UNKNOWN, r.reason


# -- specific cases ---------------------------------------------------------------------

MUTEX = make_net(["idle1", "cs1", "idle2", "cs2", "lock"], ["e1", "x1", "e2", "x2"],
                 [("idle1", "e1", 1), ("lock", "e1", 1), ("e1", "cs1", 1), ("cs1", "x1", 1), ("x1", "idle1", 1),
                  ("x1", "lock", 1), ("idle2", "e2", 1), ("lock", "e2", 1), ("e2", "cs2", 1), ("cs2", "x2", 1),
                  ("x2", "idle2", 1), ("x2", "lock", 1)], {"idle1": 1, "idle2": 1, "lock": 1})
BOTH = BoolOp("and", (Compare("ge", TokensCount(("cs1",)), IntConst(1)),
                      Compare("ge", TokensCount(("cs2",)), IntConst(1))))


def test_widening_keeps_exact_counts():
    """300 tokens do not fit 8 bits: the store widens and the answer stays exact."""
    net = make_net(["p", "q"], ["t"], [("q", "t", 1), ("t", "q", 1), ("t", "p", 1)], {"q": 1})
    b = bind(Compare("ge", TokensCount(("p",)), IntConst(300)), net)
    ans = explicit.search(net, b, timeout=120, max_states=1000)
    assert ans.answer == Reach.REACHABLE and len(ans.evidence.trace) == 300


def test_int64_overflow_is_unknown_not_wrapped():
    big = 2**63 - 2
    net = make_net(["p", "q"], ["t"], [("q", "t", 1), ("t", "q", 1), ("t", "p", 1)], {"p": big, "q": 1})
    b = bind(Compare("lt", TokensCount(("p",)), IntConst(0)), net)  # a wrapped value would be negative
    ans = explicit.search(net, b, timeout=120, max_states=1000)
    assert ans.answer == Reach.UNKNOWN and "int64" in ans.reason
    huge = make_net(["p"], ["t"], [("p", "t", 1)], {"p": 2**70})
    ans = explicit.search(huge, bind(Compare("eq", TokensCount(("p",)), IntConst(0)), huge), timeout=5)
    assert ans.answer == Reach.UNKNOWN
    # the state equation is exact at any size: p only decreases, so p > 2**70 is unreachable
    se = state_equation.prove(huge, bind(Compare("gt", TokensCount(("p",)), IntConst(2**70)), huge), deadline=within(5))
    assert se.answer == Reach.UNREACHABLE


def test_memory_limit_is_reported():
    net = make_net(["p", "q"], ["t"], [("q", "t", 1), ("t", "q", 1), ("t", "p", 1)], {"q": 1})
    ans = explicit.search(net, bind(Const(False), net), timeout=120, max_states=5000)
    assert ans.answer == Reach.UNKNOWN and "state limit" in ans.reason


def test_state_space_of_mutex():
    r = explicit.state_space(MUTEX, timeout=30)
    assert (r.complete, r.states, r.transitions, r.max_tokens_in_place, r.max_tokens_in_marking) == (True, 3, 4, 1, 3)


def test_trap_refinement_is_needed_and_certified():
    """p and q form a marked trap; the state equation alone allows emptying both, traps forbid it."""
    net = make_net(["p", "q", "r"], ["a", "b"], [("p", "a", 1), ("a", "q", 1), ("q", "b", 1), ("b", "p", 1),
                                                 ("r", "a", 1), ("r", "b", 1), ("a", "r", 1), ("b", "r", 1)],
                   {"p": 1, "r": 1})
    empty = bind(Compare("eq", TokensCount(("p", "q")), IntConst(0)), net)
    ans = state_equation.prove(net, empty, deadline=within(5))
    assert ans.answer == Reach.UNREACHABLE
    # the direct check: a certificate is accepted by the independent checker
    assert check_farkas(net, net.initial, empty, ans.evidence.certificate) == (True, "")


# -- tampered certificates --------------------------------------------------------------


def test_tampered_farkas_certificates_are_rejected():
    b = bind(BOTH, MUTEX)
    cert = dict(state_equation.prove(MUTEX, b, deadline=within(5)).evidence.certificate)
    assert check_farkas(MUTEX, MUTEX.initial, b, cert)[0]
    lam = cert["systems"][0]["lambda"]
    mu = cert["systems"][0]["mu"]
    forged = [
        {**cert, "systems": [{"lambda": [0] * len(lam), "mu": mu}]},
        {**cert, "systems": [{"lambda": lam, "mu": [1] * len(mu)}]},
        {**cert, "systems": [{"lambda": [-v for v in lam], "mu": mu}]},
        {**cert, "systems": []},
        {**cert, "traps": [["cs1"]]},
        {**cert, "systems": [{"lambda": lam[:-1], "mu": mu}]},
        {"systems": "x"},
    ]
    for c in forged:
        ok, why = check_farkas(MUTEX, MUTEX.initial, b, c)
        assert not ok and why
    # the right certificate for another initial marking (both processes in their critical sections) fails
    assert not check_farkas(MUTEX, (0, 1, 0, 1, 0), b, cert)[0]


def test_tampered_traces_are_rejected():
    b = bind(Compare("ge", TokensCount(("cs2",)), IntConst(1)), MUTEX)
    assert check_trace(MUTEX, MUTEX.initial, ("e2",), b) == (True, "")
    for bad in (("x2",), ("e1",), ("e2", "e1"), ("nope",)):
        assert not check_trace(MUTEX, MUTEX.initial, bad, b)[0]


def test_wrong_invariants_are_rejected_by_the_second_check():
    from pnrd_formal.check.induction import _recheck
    from pnrd_formal.check.smt import load_z3

    z3 = load_z3()
    b = bind(BOTH, MUTEX)
    ms = [z3.Int(f"m{i}") for i in range(5)]
    good = z3.And(ms[1] + ms[3] + ms[4] == 1, ms[0] + ms[1] == 1, ms[2] + ms[3] == 1)
    assert _recheck(z3, MUTEX, b, good, ms, 10)[0] == "yes"
    not_inductive = ms[1] + ms[3] <= 1
    assert _recheck(z3, MUTEX, b, not_inductive, ms, 10)[0] == "no"
    not_initial = ms[4] == 0
    assert _recheck(z3, MUTEX, b, not_initial, ms, 10)[0] == "no"
    too_weak = z3.BoolVal(True)
    assert _recheck(z3, MUTEX, b, too_weak, ms, 10)[0] == "no"


@pytest.mark.skipif(not HAS_INHIBITORS, reason="kernel without inhibitor arcs")
def test_inhibitor_arc_semantics_in_every_method():
    """rstart is inhibited while a writer waits: each method agrees with the firing rule."""
    net = make_net(["idle", "res", "reading", "wwait"], ["rstart", "rend", "wask"],
                   [("idle", "rstart", 1), ("res", "rstart", 1), ("rstart", "reading", 1), ("reading", "rend", 1),
                    ("rend", "idle", 1), ("rend", "res", 1), ("idle", "wask", 1), ("wask", "wwait", 1)],
                   {"idle": 2, "res": 2}, (("wwait", "rstart", 1),))
    # with the inhibitor: once a writer waits no reader starts, so 'a writer waits and two read' is
    # reachable only by reading first; 'reading after asking' needs rstart while wwait >= 1
    waits_then_fires = bind(BoolOp("and", (Compare("ge", TokensCount(("wwait",)), IntConst(1)),
                                           Fireable(("rstart",)))), net)
    assert explicit.search(net, waits_then_fires, timeout=60).answer == Reach.UNREACHABLE
    assert state_equation.prove(net, waits_then_fires, deadline=within(5)).answer == Reach.UNREACHABLE
    assert induction.prove(net, waits_then_fires, deadline=within(5)).answer == Reach.UNREACHABLE
    assert bmc.prove(net, waits_then_fires, deadline=within(5), max_depth=5).answer == Reach.UNKNOWN
    # without the inhibitor the same target is reachable: the arc is not ignored
    plain = make_net(net.places, net.transitions, net.arcs(), dict(zip(net.places, net.initial)))
    b = bind(BoolOp("and", (Compare("ge", TokensCount(("wwait",)), IntConst(1)),
                            Compare("ge", TokensCount(("reading",)), IntConst(1)))), net)
    b_plain = bind(b.formula, plain)
    ex, ex_plain = explicit.search(net, b, timeout=60), explicit.search(plain, b_plain, timeout=60)
    assert ex.answer == ex_plain.answer == Reach.REACHABLE
    assert ex.evidence.trace[0] == "rstart"  # read first: after wask, rstart is inhibited
    cyc = bind(BoolOp("and", (Compare("ge", TokensCount(("wwait",)), IntConst(1)),
                              Compare("ge", TokensCount(("reading",)), IntConst(1)),
                              Compare("eq", TokensCount(("idle",)), IntConst(0)))), net)
    # a reader then the writer: idle 0, both reachable; the order is forced by the inhibitor
    for engine in (explicit.search(net, cyc, timeout=60), bmc.prove(net, cyc, deadline=within(5), max_depth=4)):
        assert engine.answer == Reach.REACHABLE and engine.evidence.trace == ("rstart", "wask")


def test_walk_finds_a_deep_witness_as_a_simple_path():
    """Kanban with 9 cards (2.3e9 markings): every card done is deep; a walk finds it, loops cut, replayed."""
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location("check_models", Path(__file__).parents[1] / "experiments"
                                                  / "check_models.py")
    models = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(models)
    net, props = models.kanban(9)
    full = next(p for p, _, _ in props if p.id.endswith("full-output"))
    b = bind(full.formula.target, net)
    ans = walk.search(net, b, timeout=60, max_walks=50)
    assert ans.answer == Reach.REACHABLE and ans.method == "walk"
    ok, why = check_trace(net, net.initial, ans.evidence.trace, b)
    assert ok, why
    from pnrd_formal.petri.firing import fire

    m, seen = net.initial, {net.initial}
    for t in ans.evidence.trace:  # a simple path: no marking visited twice
        m = fire(net, m, t)
        assert m not in seen
        seen.add(m)
    # a walk proves reachability only: an unreachable target stays UNKNOWN, with the walks counted
    over = next(p for p, _, _ in props if p.id.endswith("overload"))
    none = walk.search(net, bind(over.formula.target, net), timeout=60, max_walks=5)
    assert none.answer == Reach.UNKNOWN and "5 random walk" in none.reason


def test_a_walk_witness_that_does_not_replay_is_not_reported(monkeypatch):
    """Broken variant: a path the kernel cannot fire is rejected by the replay, UNKNOWN, never REACHABLE."""
    b = bind(BOTH, MUTEX)
    target = bind(Compare("ge", TokensCount(("cs1",)), IntConst(1)), MUTEX)
    assert walk.search(MUTEX, target, timeout=60, max_walks=5).answer == Reach.REACHABLE
    monkeypatch.setattr(walk, "_without_loops", lambda rows, hit: [0, 1, 1][:hit + 2])  # fires a transition twice
    ans = walk.search(MUTEX, target, timeout=60, max_walks=5)
    assert ans.answer == Reach.UNKNOWN and "rejected on replay" in ans.reason
    assert walk.search(MUTEX, b, timeout=60, max_walks=5).answer == Reach.UNKNOWN  # mutual exclusion holds
