"""CTL (``check/ctl.py``): against a plain fixpoint evaluator on small nets, against the contest's consensus,
and the re-checks of every fixpoint and path against deliberately wrong ones."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnrd_formal.check import ctl, graph_certificate as gc
from pnrd_formal.check.ctl_formula import Atom, CtlBool, CtlNot, Temporal, temporal_depth, text
from pnrd_formal.check.explicit import Explorer
from pnrd_formal.check.formula import Compare, Const, Deadlock, Fireable, IntConst, TokensCount
from pnrd_formal.check.graph import Graph
from pnrd_formal.check.portfolio import Session, check_property, check_properties
from pnrd_formal.check.properties import Property, read_properties
from pnrd_formal.errors import InputError
from pnrd_formal.petri.firing import fire
from pnrd_formal.pnml import read_pnml
from tests.test_check_engines import nets, ref_enabled, ref_fire, ref_holds

DATA = Path(__file__).parent / "data" / "mcc2021"
INSTANCES = ("DoubleExponent-PT-001", "ResAllocation-PT-R002C002", "ERK-PT-000001", "Eratosthenes-PT-010")
LAW = settings(derandomize=True, max_examples=80, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# -- the plain evaluator (written apart: Python sets, Kleene iteration, AG and AF as their own fixpoints) --------


def plain_graph(net, limit=300):
    """(states, successors by state) by a plain BFS, or None past ``limit`` states."""
    index = {net.initial: 0}
    states, succ = [net.initial], []
    queue = deque([net.initial])
    while queue:
        m = queue.popleft()
        out = []
        for t in net.transitions:
            if ref_enabled(net, m, t):
                n = ref_fire(net, m, t)
                if n not in index:
                    if len(index) >= limit:
                        return None
                    index[n] = len(states)
                    states.append(n)
                    queue.append(n)
                out.append(index[n])
        succ.append(out)
    return states, succ


def plain_sat(net, f, states, succ) -> set[int]:
    everything = set(range(len(states)))
    dead = {s for s in everything if not succ[s]}

    def ex(z):
        return {s for s in everything if any(t in z for t in succ[s])}

    def ax(z):  # vacuous in a deadlock: a maximal path that ends has no next state to violate
        return {s for s in everything if all(t in z for t in succ[s])}

    def lfp(step):
        z: set[int] = set()
        while True:
            nz = step(z)
            if nz == z:
                return z
            z = nz

    def gfp(step):
        z = set(everything)
        while True:
            nz = step(z)
            if nz == z:
                return z
            z = nz

    if isinstance(f, Atom):
        return {s for s in everything if ref_holds(net, f.formula, states[s])}
    if isinstance(f, CtlNot):
        return everything - plain_sat(net, f.arg, states, succ)
    if isinstance(f, CtlBool):
        parts = [plain_sat(net, a, states, succ) for a in f.args]
        return set.intersection(*parts) if f.op == "and" else set.union(*parts)
    a = [plain_sat(net, x, states, succ) for x in f.args]
    key = (f.path, f.op)
    if key == ("E", "X"):
        return ex(a[0])
    if key == ("A", "X"):
        return ax(a[0])
    if key == ("E", "F"):
        return lfp(lambda z: a[0] | ex(z))
    if key == ("A", "F"):
        return lfp(lambda z: a[0] | (ax(z) - dead))
    if key == ("E", "G"):
        return gfp(lambda z: a[0] & (dead | ex(z)))
    if key == ("A", "G"):
        return gfp(lambda z: a[0] & ax(z))
    if key == ("E", "U"):
        return lfp(lambda z: a[1] | (a[0] & ex(z)))
    return lfp(lambda z: a[1] | ((a[0] - dead) & ax(z)))


@st.composite
def ctl_formulas(draw, net):
    atoms = st.one_of(
        st.builds(lambda p, k: Atom(Compare("ge", TokensCount((p,)), IntConst(k))), st.sampled_from(net.places),
                  st.integers(0, 3)),
        st.builds(lambda t: Atom(Fireable((t,))), st.sampled_from(net.transitions)),
        st.just(Atom(Deadlock())), st.just(Atom(Const(True))))

    def grow(inner):
        unary = st.builds(lambda q, o, x: Temporal(q, o, (x,)), st.sampled_from("EA"), st.sampled_from("XFG"), inner)
        until = st.builds(lambda q, x, y: Temporal(q, "U", (x, y)), st.sampled_from("EA"), inner, inner)
        return st.one_of(unary, until, st.builds(CtlNot, inner),
                         st.builds(lambda o, x, y: CtlBool(o, (x, y)), st.sampled_from(("and", "or")), inner, inner))

    return draw(st.recursive(atoms, grow, max_leaves=5))


def _replay(net, trace):
    m = net.initial
    for t in trace:
        m = fire(net, m, t)
    return m


@LAW
@given(st.data())
def test_ctl_matches_the_plain_fixpoint_evaluator(data):
    net = data.draw(nets())
    f = data.draw(ctl_formulas(net))
    plain = plain_graph(net)
    r = check_property(Session(net, max_states=400), Property("p", None, ctl=f), timeout=60)
    if plain is None:  # the plain BFS gave up: the checker may or may not finish, never contradict
        return
    states, succ = plain
    want = 0 in plain_sat(net, f, states, succ)
    assert r.verdict.value == ("TRUE" if want else "FALSE"), (text(f), r)
    if r.evidence.trace:  # a witness or counter-example path: it fires, independently of the checker
        _replay(net, r.evidence.trace)


def _graph(net) -> Graph:
    ex = Explorer(net, max_states=1000)
    g, why = Graph.build(ex, float("inf"))
    assert g is not None, why
    return g


@LAW
@given(st.data(), st.integers(1, 12))
def test_on_a_partial_graph_ctl_is_never_wrong(data, stored):
    """The exploration stopped after a few markings: what the explored part settles is answered, never against the
    plain evaluator on the whole graph; the rest is UNKNOWN (or decided at the initial marking)."""
    net = data.draw(nets())
    f = data.draw(ctl_formulas(net))
    plain = plain_graph(net)
    if plain is None:
        return
    states, succ = plain
    want = 0 in plain_sat(net, f, states, succ)
    r = check_property(Session(net, max_states=stored), Property("p", None, ctl=f), timeout=30)
    if r.verdict.value != "UNKNOWN":
        assert r.verdict.value == ("TRUE" if want else "FALSE"), (text(f), stored, r)
    if r.evidence.trace:
        _replay(net, r.evidence.trace)


@LAW
@given(st.data())
def test_every_wrong_membership_of_a_fixpoint_is_refused(data):
    """The re-checks characterise each fixpoint: flipping any one state of a correct set is caught."""
    net = data.draw(nets())
    if plain_graph(net, 200) is None:
        return
    g = _graph(net)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    phi, psi = rng.random(g.n) < 0.6, rng.random(g.n) < 0.3
    cases = [("EX", g.ex(phi), None, lambda z, r: gc.check_ex(g, phi, z)),
             ("EU",) + g.eu(phi, psi) + (lambda z, r: gc.check_eu(g, phi, psi, z, r),),
             ("EG",) + g.eg(phi) + (lambda z, r: gc.check_eg(g, phi, z, r),),
             ("EG ending anywhere in ψ",) + g.eg(phi, g.dead | psi) + (lambda z, r: gc.check_eg(g, phi, z, r,
                                                                                              g.dead | psi),)]
    s = data.draw(st.integers(0, g.n - 1))
    for kind, z, rank, check in cases:
        assert check(z, rank)[0], kind
        bad = z.copy()
        bad[s] = not bad[s]
        assert not check(bad, rank)[0], (kind, s)


def test_a_member_without_a_decreasing_rank_is_refused():
    """A least fixpoint's member is justified by ranks that fall to ψ: a cycle of equal ranks proves nothing."""
    from pnrd_formal.petri.net import PetriNet

    ring = PetriNet.from_arcs("ring", ["a", "b"], ["t", "u"], [("a", "t", 1), ("t", "b", 1), ("b", "u", 1),
                                                             ("u", "a", 1)], {"a": 1})
    g = _graph(ring)
    phi, psi = np.array([True, True]), np.array([False, False])
    z, rank = g.eu(phi, psi)
    assert not z.any() and gc.check_eu(g, phi, psi, z, rank)[0]
    # claim both states reach ψ (there is none): closed under the step, but the ranks cannot fall to 0
    assert not gc.check_eu(g, phi, psi, np.array([True, True]), np.array([1, 1]))[0]
    # E G over the whole ring holds; claiming it fails nowhere needs ranks that fall to a ¬φ state
    z, rank = g.eg(phi)
    assert z.all() and gc.check_eg(g, phi, z, rank)[0]
    assert not gc.check_eg(g, phi, np.array([False, False]), np.array([1, 1]))[0]


def test_a_path_that_does_not_fire_is_refused():
    net = read_pnml(DATA / "DoubleExponent-PT-001" / "model.pnml")
    g = _graph(net)
    rows = g.path(0, np.arange(g.n) == g.n - 1)
    trace = g.explorer.path(rows)
    ms = [g.explorer.marking(r) for r in rows]
    assert gc.replay_path(net, net.initial, trace, ms)[0]
    assert not gc.replay_path(net, net.initial, trace[::-1], ms)[0] or len(trace) < 2
    wrong = list(ms)
    wrong[-1] = tuple(v + 1 for v in wrong[-1])
    assert not gc.replay_path(net, net.initial, trace, wrong)[0]


# -- the contest's consensus -----------------------------------------------------------------------------------


def oracle(instance: str, ex: str) -> dict[str, str]:
    out = {}
    for line in (DATA / "oracle" / f"{instance}-{ex}.out").read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == "FORMULA":
            out[parts[1]] = parts[2]
    return out


@pytest.mark.parametrize("instance", INSTANCES)
@pytest.mark.parametrize("exam, short", [("CTLCardinality", "CTLC"), ("CTLFireability", "CTLF")])
def test_contest_ctl_formulas_agree_with_the_consensus(instance, exam, short):
    net = read_pnml(DATA / instance / "model.pnml")
    props = read_properties(DATA / instance / f"{exam}.xml")
    want = oracle(instance, short)
    for r in check_properties(net, props, timeout=30):
        assert r.verdict.value != "UNKNOWN", (r.id, r.reason)
        if want[r.id] != "?":
            assert r.verdict.value == want[r.id], (r.id, r.evidence.summary)


@pytest.mark.parametrize("semantics", ["A X false in a deadlock", "a deadlock loops on itself"])
def test_another_semantics_of_next_contradicts_the_consensus(semantics, monkeypatch):
    """The maximal-path reading is the contest's: either other reading of X in a deadlock answers some formula
    of these instances against the consensus (so the test above can fail)."""
    original = ctl._Evaluator.temporal

    def temporal(self, f):
        lo, hi = original(self, f)
        if f.op != "X":
            return lo, hi
        dead = self.g.dead
        if semantics.startswith("A X"):
            return (lo & ~dead, hi & ~dead) if f.path == "A" else (lo, hi)
        arg_lo, arg_hi = self.sat(f.args[0])
        return np.where(dead, arg_lo, lo), np.where(dead, arg_hi, hi)

    monkeypatch.setattr(ctl._Evaluator, "temporal", temporal)
    wrong = 0
    for instance in ("DoubleExponent-PT-001", "ResAllocation-PT-R002C002", "Eratosthenes-PT-010"):
        net = read_pnml(DATA / instance / "model.pnml")
        for exam, short in (("CTLCardinality", "CTLC"), ("CTLFireability", "CTLF")):
            want = oracle(instance, short)
            for r in check_properties(net, read_properties(DATA / instance / f"{exam}.xml"), timeout=30):
                wrong += want[r.id] not in ("?", r.verdict.value)
    assert wrong > 0


# -- without the graph, and reading -----------------------------------------------------------------------------


def test_without_the_graph_the_initial_marking_is_decided_from_reachability_answers():
    """E X (E F φ) and A X (A G ψ) over a net whose graph is not allowed to complete: answered ctl-local."""
    from tests.check_helpers import mutex_net

    net = mutex_net()
    both = Atom(Compare("ge", TokensCount(("cs1", "cs2")), IntConst(2)))
    f = CtlBool("and", (Temporal("E", "X", (Temporal("E", "F", (Atom(Fireable(("x2",))),)),)),
                        Temporal("A", "X", (Temporal("A", "G", (CtlNot(both),)),))))
    whole = check_property(Session(net), Property("p", None, ctl=f), timeout=30)
    assert whole.verdict.value == "TRUE" and whole.method == "ctl-explicit"
    local = check_property(Session(net, max_states=1), Property("p", None, ctl=f), timeout=30)
    assert local.verdict.value == "TRUE" and local.method == "ctl-local", local.reason
    # A G ¬both is invariant (the state equation proves it: the A X part folds to true); E X E F is asked
    assert local.evidence.certificate["parts"] and local.evidence.certificate["invariants"]
    g = CtlBool("and", (Temporal("E", "X", (Temporal("E", "F", (Atom(Fireable(("x2",))),)),)),
                        Temporal("A", "X", (Temporal("E", "F", (Atom(Fireable(("x1",))),)),))))
    local = check_property(Session(net, max_states=1), Property("p", None, ctl=g), timeout=30)
    assert local.verdict.value == "TRUE" and local.method == "ctl-local", local.reason
    assert len(local.evidence.certificate["parts"]) >= 2
    # E G needs the graph: UNKNOWN with the reason, never a guess
    eg = check_property(Session(net, max_states=1),
                        Property("p", None, ctl=Temporal("E", "G", (Atom(Fireable(("e1",))),))), timeout=5)
    assert eg.verdict.value == "UNKNOWN" and "needs the graph" in eg.reason


def _ctl_xml(formula: str) -> str:
    return ('<?xml version="1.0"?><property-set xmlns="http://mcc.lip6.fr/"><property><id>c</id>'
            f"<formula>{formula}</formula></property></property-set>")


def test_reading_ctl():
    (p,) = read_properties(_ctl_xml(
        "<all-paths><until><before><true/></before><reach><exists-path><next><deadlock/></next></exists-path>"
        "</reach></until></all-paths>"))
    assert p.formula is None and text(p.ctl) == "A (true U E X (deadlock))"
    assert temporal_depth(p.ctl) == 2
    (p,) = read_properties(_ctl_xml("<negation><exists-path><globally><true/></globally></exists-path></negation>"))
    assert text(p.ctl) == "not (E G (true))"


@pytest.mark.parametrize("formula, why", [
    ("<all-paths><until><before><true/></before></until></all-paths>", "needs 2 operands"),
    ("<all-paths><until><before><true/></before><after><true/></after></until></all-paths>", "<before> and <reach>"),
    ("<exists-path><sometimes><true/></sometimes></exists-path>", "expected next, finally, globally or until"),
])
def test_malformed_ctl_is_bad_input(formula, why):
    with pytest.raises(InputError, match=why):
        read_properties(_ctl_xml(formula))


def test_columns_keep_only_what_their_byte_budget_holds():
    import numpy as np

    from pnrd_formal.check.formula import Columns

    data = np.arange(40, dtype=np.int64).reshape(10, 4)
    fetched = []

    def fetch(i):
        fetched.append(i)
        return data[:, i].copy()

    cols = Columns(10, fetch, max_cache_bytes=2 * 80)  # room for two columns of 10 int64
    for i in (0, 1, 2, 0, 2):
        assert list(cols[i]) == list(data[:, i])  # every answer exact, cached or fetched again
    assert fetched == [0, 1, 2, 2]  # 0 and 1 kept; 2 did not fit and was fetched again
    unbounded = Columns(10, fetch)
    fetched.clear()
    for i in (0, 1, 2, 0, 2):
        unbounded[i]
    assert fetched == [0, 1, 2]
