"""CTL simplified by invariant state subformulas (``check/ctl_simplify.py``): folding keeps the truth wherever the
assumed invariants hold (against the plain fixpoint evaluator), only proved invariants are assumed, and a formula
folded to a constant is answered from the proofs."""

from __future__ import annotations

import time

from hypothesis import given
from hypothesis import strategies as st

from pnrd_formal.check.ctl_formula import Atom, CtlBool, CtlNot, Temporal
from pnrd_formal.check.ctl_simplify import fold, parts, simplify, units
from pnrd_formal.check.formula import BoolOp, Compare, Const, Deadlock, IntConst, Not, TokensCount
from pnrd_formal.check.portfolio import Session, check_property
from pnrd_formal.check.properties import Property
from pnrd_formal.petri.net import PetriNet
from tests.check_helpers import mutex_net
from tests.test_check_ctl import LAW, ctl_formulas, plain_graph, plain_sat
from tests.test_check_engines import nets, ref_holds


@LAW
@given(st.data())
def test_folding_true_invariants_keeps_the_truth(data):
    """Any set of state subformulas (maximal ones and their operands) that are really invariant on the reachable
    markings (found by brute force), folded: the formula's truth at m0 is the plain evaluator's."""
    net = data.draw(nets())
    graph = plain_graph(net)
    if graph is None:
        return
    states, succ = graph
    f = data.draw(ctl_formulas(net))
    known = {}
    queue = units(f)
    while queue:  # each maximal state subformula and, below it, every operand of and/or/not
        s = queue.pop(0)
        queue.extend(parts(s))
        values = {bool(ref_holds(net, s, m)) for m in states}
        if len(values) == 1 and data.draw(st.booleans()):
            known[s] = values.pop()
    want = 0 in plain_sat(net, f, states, succ)
    assert (0 in plain_sat(net, fold(f, known), states, succ)) == want, (f, known)


def test_next_over_constants_keeps_the_deadlocks():
    """E X true is "not a deadlock" and A X false "a deadlock" (maximal paths), never constants."""
    t, f = Atom(Const(True)), Atom(Const(False))
    assert fold(Temporal("E", "X", (t,)), {}) == Atom(Not(Deadlock()))
    assert fold(Temporal("A", "X", (f,)), {}) == Atom(Deadlock())
    assert fold(Temporal("E", "X", (f,)), {}) == f and fold(Temporal("A", "X", (t,)), {}) == t
    g = Atom(Compare("ge", TokensCount(("p",)), IntConst(1)))
    assert fold(Temporal("A", "U", (t, g)), {}) == Temporal("A", "F", (g,))
    assert fold(Temporal("E", "U", (f, g)), {}) == g


def test_only_proved_invariants_are_folded():
    """a -> b: a >= 1 holds at m0 but not after t. Assumed invariant (the broken variant), A G (a >= 1) would fold
    to true; simplify proves nothing about it, and the answer is FALSE."""
    net = PetriNet.from_arcs("move", ["a", "b"], ["t"], [("a", "t", 1), ("t", "b", 1)], {"a": 1})
    a1 = Compare("ge", TokensCount(("a",)), IntConst(1))
    f = Temporal("A", "G", (Atom(a1),))
    assert fold(f, {a1: True}) == Atom(Const(True))  # what a wrong assumption would give
    got, proofs = simplify(Session(net), f, deadline=time.perf_counter() + 10)
    assert got == f and proofs == []
    assert check_property(Session(net), Property("p", None, ctl=f), timeout=10).verdict.value == "FALSE"


def test_a_formula_folded_to_a_constant_is_answered_from_its_proofs():
    """The mutex: cs1 + cs2 <= 1 is invariant (the state equation proves it). E F A G of it folds to true, answered
    without the graph (a store of one marking), each proof in the evidence."""
    net = mutex_net()
    safe = Atom(Compare("le", TokensCount(("cs1", "cs2")), IntConst(1)))
    f = Temporal("E", "F", (Temporal("A", "G", (safe,)),))
    r = check_property(Session(net, max_states=1), Property("p", None, ctl=f), timeout=20)
    assert (r.verdict.value, r.method) == ("TRUE", "ctl-simplify"), r
    (proof,) = r.evidence.certificate["invariants"]
    assert proof["invariant"] is True and proof["evidence"]["kind"] == "farkas"
    # a formula left with a temporal part carries the proofs beside its own evidence
    g = CtlBool("and", (Temporal("A", "G", (safe,)), Temporal("E", "F", (CtlNot(Atom(Deadlock())),))))
    r = check_property(Session(net), Property("p", None, ctl=g), timeout=20)
    assert r.verdict.value == "TRUE" and r.evidence.certificate["invariants"], r


def test_an_operand_proved_invariant_folds_inside_its_state_formula():
    """(cs1 + cs2 >= 2) or fireable(e1): the disjunction is not invariant, its first operand is (false everywhere):
    what is left is fireable(e1)."""
    from pnrd_formal.check.formula import Fireable

    net = mutex_net()
    both = Compare("ge", TokensCount(("cs1", "cs2")), IntConst(2))
    f = Temporal("A", "G", (Atom(BoolOp("or", (both, Fireable(("e1",))))),))
    got, proofs = simplify(Session(net), f, deadline=time.perf_counter() + 20)
    assert got == Temporal("A", "G", (Atom(Fireable(("e1",))),)) and [p["invariant"] for p in proofs] == [False]
