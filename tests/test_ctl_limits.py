"""CTL within its limits: the subformula sets counted against the one memory budget, the fixpoints stopped at the deadline.

Each test builds the graph first (outside any limit), then gives the evaluation a budget or a
deadline that it cannot meet, and asserts UNKNOWN with the reason -- never an answer past the
limit, never a partial set used as if complete. The memory test also runs a broken evaluator
(its estimate of the sets held set to 0) to show that the check is what holds the budget: the
same formula then allocates more than the limit leaves.
"""

from __future__ import annotations

import time
import tracemalloc

import pytest

from pnrd_formal.check import _graph_jit, ctl, graph as graph_mod
from pnrd_formal.check.ctl_formula import Atom, CtlBool, Temporal
from pnrd_formal.check.explicit import Explorer
from pnrd_formal.check.formula import Compare, IntConst, TokensCount
from pnrd_formal.check.graph import Graph, TimeUp
from pnrd_formal.check.portfolio import Session, check_property
from pnrd_formal.check.properties import Property
from pnrd_formal.petri.net import PetriNet

from tests.test_check_limits import ring_of_processes as ring


@pytest.fixture(scope="module")
def net() -> PetriNet:
    return ring(16)  # 39,203 markings


def _session(net: PetriNet, work: float) -> Session:
    """A session whose explorer holds the complete store and whose limit is the graph with ``work`` bytes a state."""
    ex = Explorer(net, max_bytes=1 << 30)
    ex.exhaust()
    assert ex.complete
    ex.max_bytes = Graph.need(ex, work=work)
    s = Session(net)
    s.memo["explicit"] = ex
    return s


def _deep(net: PetriNet, depth: int):
    """E G (E F a1 and (E F a2 and (...))): the left operand of each 'and' is held while its right one is computed,
    so ``depth`` sets are alive at once; E G needs the graph (no answer at the initial marking without it)."""
    f = Temporal("E", "F", (Atom(Compare("ge", TokensCount(("busy0",)), IntConst(1))),))
    for k in range(1, depth):
        atom = Atom(Compare("ge", TokensCount((f"busy{k % 16}", "res")), IntConst(k % 5)))
        f = CtlBool("and", (Temporal("E", "F", (atom,)), f))
    return Temporal("E", "G", (f,))


def test_sets_that_do_not_fit_beside_the_graph_give_unknown_with_the_reason(net, monkeypatch):
    session = _session(net, work=graph_mod.WORK_BYTES_PER_STATE)  # the graph's standard reservation, no more
    f = _deep(net, 120)  # 120 sets of a byte a state: more than the 64 bytes a state reserved
    r = check_property(session, Property("p", None, ctl=f), timeout=20)
    assert r.verdict.value == "UNKNOWN", r
    assert "the graph and the subformula sets do not fit in" in r.reason, r.reason
    g, _ = session.graph(float("inf"), partial=True)
    assert g is not None and g.complete
    g.reverse()  # counted in the graph's own bytes: built before the evaluation is measured
    room = Graph.spare_bytes(g.explorer, work=0)

    # the broken variant: the sets held and the steps' needs estimated at 0 -- the formula is answered, and its
    # allocations pass what the limit leaves beside the store and the graph
    monkeypatch.setattr(ctl._Evaluator, "held", lambda self: 0)
    real = ctl._Evaluator._needs
    monkeypatch.setattr(ctl._Evaluator, "_needs", lambda self, nbytes, what: real(self, 0, what))
    tracemalloc.start()
    try:
        truth, _ = ctl.decide_on_graph(g, net, f)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert truth is not None
    assert peak > room, (peak, room)


def test_a_formula_that_fits_stays_within_what_the_graph_leaves(net):
    """The accounting bounds the allocation: with the least budget (of those tried) under which the formula passes
    its checks, what it allocates stays within the room it was given."""
    f = _deep(net, 20)
    for work in (64, 96, 128, 192, 256, 384, 512, 1024):
        session = _session(net, work)
        g, _ = session.graph(float("inf"), partial=True)
        g.reverse()
        room = Graph.spare_bytes(g.explorer, work=0)
        tracemalloc.start()
        try:
            truth, _ = ctl.decide_on_graph(g, net, f)
        except ctl._NoRoom:
            continue
        finally:
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        assert truth is not None
        assert peak <= room, (work, peak, room)
        return
    pytest.fail("the formula did not fit any budget tried")


def test_a_deadline_inside_a_fixpoint_gives_unknown_on_time(net, monkeypatch):
    """The fixpoint runs in pieces; here each piece walks 8 edges and takes a millisecond more, so that the whole
    fixpoint on this graph (one piece a state) would take 40 s. The deadline passes inside it: UNKNOWN (time limit)
    within a few pieces, the fixpoint left unfinished."""
    session = _session(net, work=graph_mod.WORK_BYTES_PER_STATE)
    g, _ = session.graph(float("inf"), partial=True)
    g.reverse()
    monkeypatch.setattr(graph_mod, "WORK_PER_CALL", 8)
    pieces = []
    real = _graph_jit.until_steps

    def slow(*args):
        time.sleep(0.001)
        pieces.append(real(*args))  # (head, tail) after each piece
        return pieces[-1]

    monkeypatch.setattr(_graph_jit, "until_steps", slow)
    # nearly every state (all but those with every resource taken): a long BFS; not invariant, so it does not fold
    f = Temporal("E", "F", (Atom(Compare("ge", TokensCount(("res",)), IntConst(1))),))
    budget = 0.05
    t0 = time.perf_counter()
    r = check_property(session, Property("p", None, ctl=f), timeout=budget)
    took = time.perf_counter() - t0
    assert r.verdict.value == "UNKNOWN" and "time limit" in r.reason, r
    assert took < budget + 0.5, took
    assert len(pieces) > 1 and pieces[-1][0] < pieces[-1][1], "stopped inside the fixpoint, its queue not empty"
    assert len(pieces) < 1000
    monkeypatch.setattr(_graph_jit, "until_steps", real)  # at full speed the same fixpoint completes and answers
    r = check_property(session, Property("p", None, ctl=f), timeout=60)
    assert r.verdict.value == "TRUE"


def test_an_interrupted_fixpoint_returns_nothing(net):
    session = _session(net, work=graph_mod.WORK_BYTES_PER_STATE)
    g, _ = session.graph(float("inf"), partial=True)
    phi = g.dead | True
    with pytest.raises(TimeUp):
        g.eu(phi, ~phi, deadline=time.perf_counter())
    with pytest.raises(TimeUp):
        g.eg(phi, deadline=time.perf_counter())
    z, _ = g.eg(phi)
    assert z.all()
