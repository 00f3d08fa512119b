"""CTL of the Model Checking Contest (CTLCardinality, CTLFireability): decide on the graph, explain.

The formulas (:mod:`pnrd_formal.check.ctl_formula`) nest path quantifiers (E, A) over X, F, G
and U inside Boolean connectives, around the reachability language's state formulas.

Semantics: maximal paths, as the contest uses them -- a path ends in a deadlock or goes on
forever. So E X φ is false in a deadlock and A X φ true (no successor violates φ); E G φ
holds in a deadlock that satisfies φ (its maximal path is itself); A F φ and A[φ U ψ] fail
in a deadlock that has not met their goal. (Checked against the contest's consensus on its
CTL formulas: ``experiments/mcc_benchmark.py``.)

Decision procedure, in order:

1. **The complete graph** (:class:`~pnrd_formal.check.graph.Graph`): every subformula's set
   of states by the usual fixpoints (E[φ U ψ] by a backward search, E G by counting
   successors, A[φ U ψ] by counting the successors still outside), each fixpoint's set
   re-checked state by state from its ranks (:mod:`pnrd_formal.check.graph_certificate`:
   the second path). Where the formula's outermost temporal operator has one, the verdict
   carries a path -- a witness of E X / E F / E U / E G, a counter-example of A X / A G /
   A F / A U -- whose firings are replayed on the kernel and whose end is evaluated exactly
   when it is a state formula.
2. **Without the graph**, at the initial marking: Boolean connectives, E X / A X over the
   initial marking's successors (fired on the kernel), and E F / A G of a state formula
   answered by the reachability portfolio from that marking (each answer with its own
   re-checked evidence). Anything else is UNKNOWN with the reason.
"""

from __future__ import annotations

import time
import weakref
from typing import Any

import numpy as np

from pnrd_formal.check.ctl_formula import Atom, Ctl, CtlBool, CtlNot, Temporal, state_formula, text as ctl_text
from pnrd_formal.check.ctl_simplify import simplify
from pnrd_formal.check.formula import Const, Formula, Quantifier, StateFormula, bind, holds_many, text as state_text
from pnrd_formal.check.graph import TimeUp as _TimeUp
from pnrd_formal.check.result import Evidence, PropertyResult, Verdict
from pnrd_formal.limits import CTL_MAX_LASSO
from pnrd_formal.petri.net import PetriNet


# -- deciding on the complete graph ------------------------------------------------------------

#: rows a state formula is evaluated on at once (its unpacked columns and temporaries are this long), the deadline
#: looked at between two blocks
_ATOM_ROWS = 1 << 16
#: bytes the unpacked columns of one block may keep (each further column is fetched again when asked)
_ATOM_CACHE = 16 << 20
#: bytes a row of one block's evaluation takes beside its cached columns (the int64 temporaries of a sum, a column's
#: copy, a comparison)
_ATOM_ROW_BYTES = 32
#: bytes a step of an E G lasso takes while it is walked (its row in a list and a dict, as Python objects)
_LASSO_STEP_BYTES = 160
#: share of a property's time for proving its state subformulas invariant (:mod:`pnrd_formal.check.ctl_simplify`)
_SIMPLIFY_SHARE = 0.25
#: least memory a reachability question at the initial marking is started with beside a graph (else UNKNOWN)
_LOCAL_MIN_BYTES = 16 << 20


class _Evaluator:
    """Per subformula, the states where it surely holds (``low``) and where it may hold (``high``).

    On a complete graph the two are one set. On a partial one, a frontier row (stored, not
    expanded) has an unknown future: whatever depends on it is in ``high`` and not in ``low``.
    Every temporal operator is one of three fixpoints -- E X, E U, E G -- on the sets of its
    operands (A X, A G, E F, A F and A U by duality, the maximal-path semantics kept: ¬A[φ U ψ]
    is E[¬ψ U ¬φ ∧ ¬ψ] ∨ E G ¬ψ), each computed twice on a partial graph (for ``low`` the
    frontier has no future; for ``high`` any) and each re-checked state by state.

    Memory: a subformula's sets live until its parent is computed (only the outer operator's
    operands, ``keep``, stay for the path that explains the answer). Before each step the
    sets alive and what the step allocates (:data:`~pnrd_formal.check.graph.FIX_BYTES`, a
    state formula's block) are checked against what the memory limit leaves beside the store
    and the graph; a step that does not fit raises :class:`_NoRoom`. Time: ``deadline`` is
    looked at between blocks of rows and pieces of the fixpoints (:class:`_TimeUp`).
    """

    def __init__(self, graph, net: PetriNet, deadline: float = float("inf"), keep: tuple[int, ...] = ()) -> None:
        from pnrd_formal.check.graph import Graph

        self.g = graph
        self.net = net
        self.deadline = deadline
        self.exact = graph.complete
        ex = graph.explorer
        self.limit = ex.max_bytes
        self.room = Graph.spare_bytes(ex, work=0)  # what the store and the graph's arrays leave
        self.keep = set(keep)
        self.kept: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._live: list[weakref.ref] = []
        self.checked: list[str] = []

    # -- the budget -----------------------------------------------------------------------------

    def held(self) -> int:
        """Bytes of the sets alive now."""
        self._live = [r for r in self._live if r() is not None]
        return sum(r().nbytes for r in self._live)

    def _needs(self, nbytes: int, what: str) -> None:
        """Refuse (:class:`_NoRoom`) a step of ``nbytes`` that does not fit beside the sets alive."""
        held = self.held()
        if held + nbytes > self.room:
            mib = 1 << 20
            raise _NoRoom(f"the graph and the subformula sets do not fit in {self.limit / mib:,.0f} MiB: {what} needs "
                          f"{nbytes / mib:,.1f} MiB beside {held / mib:,.1f} MiB of sets, and the store and the graph "
                          f"of {self.g.n:,} markings leave {self.room / mib:,.1f} MiB")

    def _own(self, *arrays: np.ndarray) -> None:
        for a in arrays:
            self._live.append(weakref.ref(a))

    def _due(self) -> None:
        if time.perf_counter() >= self.deadline:
            raise _TimeUp()

    # -- sets ---------------------------------------------------------------------------------

    def atom(self, f: StateFormula) -> np.ndarray:
        """A state formula on every stored marking, exact (a frontier row's deadlock from the arcs), a block of rows
        at a time."""
        from pnrd_formal.check.formula import Deadlock, nodes

        g, b = self.g, bind(f, self.net)
        rows = min(g.n, _ATOM_ROWS)
        read = len(self.net.places) if any(isinstance(x, Deadlock) for x in nodes(f)) else \
            len(set(b.place.values()) | {i for j in b.transition.values() for i, _ in b.pre[j] + b.inh[j]})
        cache = min(_ATOM_CACHE, 8 * rows * max(1, read))  # the columns it reads, unpacked (int64)
        self._needs(g.n + cache + _ATOM_ROW_BYTES * rows, "a state formula")
        out = np.empty(g.n, dtype=bool)
        ex, lo = g.explorer, 0
        while lo < g.n:
            self._due()
            hi = min(g.n, lo + rows)
            if lo < g.expanded < hi:  # the expanded rows' deadlocks are the store's; the frontier's from the arcs
                hi = g.expanded
            dead = g.dead[lo:hi] if hi <= g.expanded else None
            out[lo:hi] = holds_many(b, ex.columns(lo, hi, max_cache_bytes=cache), dead)
            lo = hi
        self._own(out)
        return out

    def _pair(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._own(lo) if hi is lo else self._own(lo, hi)
        return lo, hi

    @staticmethod
    def _bytes(x: tuple[np.ndarray, np.ndarray]) -> int:
        return x[0].nbytes + (0 if x[1] is x[0] else x[1].nbytes)

    def neg(self, x: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        self._needs(self._bytes(x), "a negation")
        lo = ~x[1]
        return self._pair(lo, lo if x[1] is x[0] else ~x[0])

    def both(self, op, x, y, what: str) -> tuple[np.ndarray, np.ndarray]:
        """``op`` (np.logical_and, np.logical_or) of two pairs, as new sets."""
        shared = x[1] is x[0] and y[1] is y[0]
        self._needs(self.g.n * (1 if shared else 2), what)
        lo = op(x[0], y[0])
        return self._pair(lo, lo if shared else op(x[1], y[1]))

    def copy(self, x: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        self._needs(self._bytes(x), "a copy")
        lo = x[0].copy()
        return self._pair(lo, lo if x[1] is x[0] else x[1].copy())

    def full(self) -> tuple[np.ndarray, np.ndarray]:
        self._needs(self.g.n, "the set of every state")
        t = np.ones(self.g.n, dtype=bool)
        return self._pair(t, t)

    def sat(self, f: Ctl) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of ``f``: fresh sets the caller may change, except those kept."""
        key = id(f)
        if key in self.kept:
            return self.kept[key]
        self._due()  # between two subformulas
        if isinstance(f, Atom):
            v = self.atom(f.formula)
            out = (v, v)
        elif isinstance(f, CtlNot):
            out = self.neg(self.sat(f.arg))
        elif isinstance(f, CtlBool):
            out = self.combine(f.op, f.args)
        else:
            out = self.temporal(f)
        if key in self.keep:
            self.kept[key] = out
        return out

    def combine(self, op: str, args: tuple[Ctl, ...]) -> tuple[np.ndarray, np.ndarray]:
        """``and`` / ``or`` of the operands, folded in place into the first one's sets."""
        fn = np.logical_and if op == "and" else np.logical_or
        acc = None
        for a in args:
            x = self.sat(a)
            if acc is None:
                acc = self.copy(x) if id(a) in self.keep else x
                continue
            if acc[1] is acc[0] and x[1] is not x[0]:  # low and high part from here on
                self._needs(self.g.n, f"an '{op}'")
                acc = self._pair(acc[0], acc[0].copy())
            fn(acc[0], x[0], out=acc[0])
            if acc[1] is not acc[0]:
                fn(acc[1], x[1], out=acc[1])
            del x
        return acc

    def _fix(self, kind: str, phi, psi=None) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of E X φ, E[φ U ψ] or E G φ from the (low, high) of φ and ψ, each re-checked."""
        from pnrd_formal.check import graph_certificate as gc

        g, dl = self.g, self.deadline
        out = []
        for side in ((0, 1) if not self.exact else (0,)):
            self._needs(g.fix_bytes(kind), f"the {kind} fixpoint")
            ph = phi[side]
            ps = psi[side] if psi is not None else None
            front = g.frontier if side == 1 else None  # high: a frontier row may go anywhere
            if kind == "EX":
                z = g.ex(ph, dl)
                ok, why = gc.check_ex(g, ph, z, dl)
                if front is not None:
                    z |= front
            elif kind == "EU":
                goal = ps if front is None else ps | (ph & front)
                z, rank = g.eu(ph, goal, dl)
                ok, why = gc.check_eu(g, ph, goal, z, rank, dl)
                del goal, rank
            else:
                inner = ph if front is not None else ph & ~g.frontier
                ends = g.dead if front is None else g.dead | front
                z, rank = g.eg(inner, ends, dl)
                ok, why = gc.check_eg(g, inner, z, rank, ends, dl)
                del inner, ends, rank
            if not ok:  # pragma: no cover - the two paths disagree: never answer
                raise _Disagree(f"{kind} fixpoint rejected by its re-check: {why}")
            self.checked.append(kind)
            self._own(z)
            out.append(z)
        return (out[0], out[0]) if self.exact else (out[0], out[1])

    def temporal(self, f: Temporal) -> tuple[np.ndarray, np.ndarray]:
        and_, or_ = np.logical_and, np.logical_or
        phi = self.sat(f.args[0])
        key = (f.path, f.op)
        if key == ("E", "X"):
            return self._fix("EX", phi)
        if key == ("A", "X"):
            return self.neg(self._fix("EX", self.neg(phi)))
        if key == ("E", "F"):
            return self._fix("EU", self.full(), phi)
        if key == ("A", "G"):
            return self.neg(self._fix("EU", self.full(), self.neg(phi)))
        if key == ("E", "G"):
            return self._fix("EG", phi)
        if key == ("A", "F"):
            return self.neg(self._fix("EG", self.neg(phi)))
        psi = self.sat(f.args[1])
        if key == ("E", "U"):
            return self._fix("EU", phi, psi)
        # A[φ U ψ] = ¬(E[¬ψ U (¬φ ∧ ¬ψ)] ∨ E G ¬ψ)
        not_psi = self.neg(psi)
        del psi
        stop = self.both(and_, self.neg(phi), not_psi, "an 'and'")
        del phi
        until = self._fix("EU", not_psi, stop)
        del stop
        return self.neg(self.both(or_, until, self._fix("EG", not_psi), "an 'or'"))


class _Disagree(Exception):
    """A fixpoint and its re-check disagree (reported UNKNOWN, never answered)."""


class _NoRoom(Exception):
    """A step's sets do not fit what the memory limit leaves beside the store and the graph (reported UNKNOWN)."""


def _outer(f: Ctl) -> tuple[Temporal | None, bool]:
    """The outermost temporal operator under negations only, and whether an odd number of negations wrap it."""
    flip = False
    while isinstance(f, CtlNot):
        f, flip = f.arg, not flip
    return (f, flip) if isinstance(f, Temporal) else (None, flip)


def _explain(ev: _Evaluator, f: Temporal, truth: bool) -> tuple[list[int], int, str]:
    """A path from the initial state that shows ``f``'s truth value there, when its logic has one.

    Returns (rows, loop_start or -1, what the path shows); ``([], -1, "")`` without a path.
    Witnesses of E X / E F / E U / E G when true, counter-examples of A X / A G / A F / A U when
    false (the witness of the dual E formula). The path runs through states where its claims
    surely hold (the ``low`` sets), so a partial graph's frontier never carries one. Within the
    evaluator's budget and deadline (:class:`_NoRoom`, :class:`_TimeUp`).
    """
    g, dl = ev.g, ev.deadline
    if f.path == "E" and not truth or f.path == "A" and truth:
        return [], -1, ""
    neg = f.path == "A"  # a counter-example: the witness of E X ¬φ, E F ¬φ, E G ¬φ, ...
    surely = []  # the operands (negated) for sure
    for a in f.args:
        lo, hi = ev.sat(a)
        if neg:
            ev._needs(g.n, "a counter-example's operand")
            lo = ~hi
            ev._own(lo)
        surely.append(lo)
    phi = surely[0]
    if f.op == "X":
        hit = next((int(t) for t in g.successors(0) if phi[t]), None)
        return ([0, hit], -1, "a successor " + ("violating" if neg else "satisfying") + " the operand") \
            if hit is not None else ([], -1, "")
    if f.op == "U" or (f.op == "F") != neg:  # a shortest path below
        ev._needs(g.fix_bytes("path"), "the path that explains the answer")
    if f.op == "F" and not neg or f.op == "G" and neg:
        rows = g.path(0, phi, deadline=dl)
        return rows, -1, "a path to a marking " + ("violating" if neg else "satisfying") + " the operand"
    if f.op == "U" and not neg:
        rows = g.path(0, surely[1], surely[0] & ~g.frontier, deadline=dl)
        return rows, -1, "a path through the 'before' operand to the 'reach' operand"
    if f.op == "U":  # A[φ U ψ] false: a path through ¬ψ to ¬φ ∧ ¬ψ, else E G ¬ψ
        not_phi, not_psi = surely
        rows = g.path(0, not_phi & not_psi, not_psi & ~g.frontier, deadline=dl)
        if rows:
            return rows, -1, "a path without 'reach' to a marking without 'before' either"
        ev._needs(g.fix_bytes("EG"), "the path that explains the answer")
        inside, _ = g.eg(not_psi & ~g.frontier, deadline=dl)
    else:  # E G φ, or A F φ's counter-example E G ¬φ
        ev._needs(g.fix_bytes("EG"), "the path that explains the answer")
        inside, _ = g.eg(phi & ~g.frontier, deadline=dl)
    ev._needs(_LASSO_STEP_BYTES * min(g.n, CTL_MAX_LASSO), "the lasso that explains the answer")
    rows, loop = _lasso(g, inside, dl)
    shows = "a path within the operand's states ending in a deadlock" if loop < 0 else \
        "a path within the operand's states closing a cycle"
    return rows, loop, shows


def _lasso(g, inside: np.ndarray, deadline: float = float("inf")) -> tuple[list[int], int]:
    """Walk from the initial state within ``inside`` (an E G set holding it) to a deadlock or a revisited state."""
    if not inside[0]:
        return [], -1
    rows, seen = [0], {0: 0}
    while len(rows) <= CTL_MAX_LASSO:
        if len(rows) % 1024 == 0 and time.perf_counter() >= deadline:
            raise _TimeUp()
        s = rows[-1]
        if g.dead[s]:
            return rows, -1
        nxt = [int(t) for t in g.successors(s) if inside[t]]
        if not nxt:  # pragma: no cover - an E G set is closed: a live member has a successor inside
            return [], -1
        fresh = next((t for t in nxt if t not in seen), None)
        if fresh is None:
            return rows + [nxt[0]], seen[nxt[0]]
        seen[fresh] = len(rows)
        rows.append(fresh)
    return [], -1


def _trace(ex, rows: list[int], deadline: float) -> tuple[str, ...]:
    """The transitions along ``rows``, a thousand steps at a time between two looks at the deadline."""
    names: list[str] = []
    for k in range(0, len(rows) - 1, 1024):
        if time.perf_counter() >= deadline:
            raise _TimeUp()
        names += ex.path(rows[k:k + 1025])
    return tuple(names)


def _path_check(net: PetriNet, f: Temporal, ms: list[tuple[int, ...]], loop: int) -> tuple[bool, str]:
    """Evaluate exactly, along the path, what it claims of the operands that are state formulas.

    A path for E X / E F / A X / A G claims the operand (or its negation) at its end; an E G
    lasso (or A F's counter-example) at every marking, and a deadlock at its end when it does
    not loop; an E U witness 'before' on the way and 'reach' at the end; an A U
    counter-example 'not reach' all along. A temporal operand's truth is the re-checked
    fixpoint's and is not evaluated here.
    """
    from pnrd_formal.petri.firing import enabled_indices

    neg = f.path == "A"
    a = f.args
    if f.op == "X" or (f.op, neg) in (("F", False), ("G", True)):
        claims = [(a[0], ms[-1], not neg)]
    elif f.op in ("F", "G"):
        claims = [(a[0], m, not neg) for m in ms]
        if loop < 0 and enabled_indices(net, ms[-1]):
            return False, "the path's last marking is not a deadlock"
    elif not neg:
        claims = [(a[0], m, True) for m in ms[:-1]] + [(a[1], ms[-1], True)]
    else:
        claims = [(a[1], m, False) for m in ms]
    for op, m, want in claims:
        if isinstance(op, Atom) and bind(op.formula, net).holds(m) != want:
            return False, f"a marking of the path does not {'satisfy' if want else 'violate'} {state_text(op.formula)}"
    return True, ""


def decide_on_graph(graph, net: PetriNet, formula: Ctl, deadline: float = float("inf")
                    ) -> tuple[bool | None, Evidence]:
    """Decide ``formula`` at the initial marking on the graph, complete or partial (None: the explored part does not
    settle it); raise :class:`_Disagree` if a re-check fails, :class:`_TimeUp` past ``deadline``, :class:`_NoRoom`
    when the formula's sets do not fit the memory limit beside the graph.

    The path that explains a verdict comes within what is left of both: when either runs out
    first the verdict stands on its re-checked fixpoints alone, and the evidence says so.
    """
    from pnrd_formal.check.graph_certificate import replay_path

    outer, flip = _outer(formula)
    ev = _Evaluator(graph, net, deadline, keep=tuple(id(a) for a in outer.args) if outer is not None else ())
    low, high = ev.sat(formula)
    if bool(low[0]) == bool(high[0]):
        truth: bool | None = bool(low[0])
    else:
        return None, Evidence("none", "")
    del low, high
    where = (f"complete graph of {graph.n:,} markings" if graph.complete else
             f"partial graph of {graph.n:,} stored markings ({graph.expanded:,} expanded): the value holds "
             "whatever the unexplored part does")
    summary = (f"{where} and {graph.edges:,} edges; {len(ev.checked)} fixpoint(s) "
               f"({', '.join(ev.checked) or 'none'}) re-checked state by state")
    cert: dict[str, Any] = {"states": graph.n, "expanded": graph.expanded, "complete": graph.complete,
                            "edges": graph.edges, "fixpoints": list(ev.checked)}
    trace: tuple[str, ...] = ()
    if outer is not None:
        try:
            rows, loop, shows = _explain(ev, outer, truth != flip)
            if rows:
                ex = graph.explorer
                ev._needs(len(rows) * (64 + 8 * len(net.places)), "the path's markings")  # tuples of small ints
                steps = _trace(ex, rows, deadline)
                ms = [ex.marking(r) for r in rows]
                ok, why = replay_path(net, ex.m0, steps, ms, deadline)
                if ok:
                    ok, why = _path_check(net, outer, ms, loop)
                if not ok:
                    raise _Disagree(f"the path rejected on replay: {why}")
                trace = steps
                kind = "witness" if outer.path == "E" else "counter-example"
                summary += f"; {kind} of the outer {outer.path} {outer.op}: {shows}, {len(trace)} firing(s) replayed " \
                           "on the kernel"
                if loop >= 0:
                    summary += f" (a cycle back to step {loop})"
                    cert["loop_start"] = loop
        except _TimeUp:
            summary += "; no path shown (time limit): the verdict stands on the re-checked fixpoints"
        except _NoRoom as exc:
            summary += f"; no path shown ({exc}): the verdict stands on the re-checked fixpoints"
    return truth, Evidence("exhaustive" if not trace else "trace", summary, trace, cert)


# -- the checker's entry -----------------------------------------------------------------------


def check(session, prop, *, deadline: float, fold_invariants: bool = True) -> PropertyResult:
    """Answer one CTL property by ``deadline`` (a perf_counter instant; see module doc): on the complete graph, else
    at the initial marking, else UNKNOWN."""
    from pnrd_formal.check.explicit import _warm
    from pnrd_formal.check.graph import warm

    _warm()  # loaded already where the caller warmed the kernels before its clock (methods.warm)
    warm()
    t0 = time.perf_counter()
    formula, proofs = prop.ctl, []
    if fold_invariants:  # the state equation's proofs (``--method explicit`` asks for the graph alone)
        formula, proofs = simplify(session, prop.ctl, deadline=t0 + (deadline - t0) * _SIMPLIFY_SHARE)
    if isinstance(formula, Atom) and isinstance(formula.formula, Const):
        value = str(formula.formula.value).lower()
        summary = (f"{len(proofs)} state subformula(s) proved invariant over the reachable markings (state equation, "
                   f"Farkas certificates re-checked exactly) fold the formula to {value}" if proofs else
                   f"the formula's constants fold it to {value} (maximal-path semantics)")
        return PropertyResult(prop.id, Verdict.TRUE if formula.formula.value else Verdict.FALSE, "ctl-simplify",
                              time.perf_counter() - t0, Evidence("composite", summary,
                                                                 certificate={"invariants": proofs}))
    result = _decide(session, prop, formula, deadline, t0)
    if proofs and result.verdict != Verdict.UNKNOWN:  # the answer rests on the invariants too: they go with it
        ev = result.evidence
        result = PropertyResult(result.id, result.verdict, result.method, result.seconds, Evidence(
            ev.kind, f"{ev.summary} (after {len(proofs)} invariant state subformula(s) folded: "
            f"{ctl_text(formula)})", ev.trace, {**dict(ev.certificate), "invariants": proofs}, ev.reduction),
            result.reason)
    return result


def _decide(session, prop, formula: Ctl, deadline: float, t0: float) -> PropertyResult:
    """The formula (perhaps simplified) on the graph, else at the initial marking, else UNKNOWN (module doc)."""
    from pnrd_formal.check.graph import Graph

    graph, why = session.graph(deadline, partial=True)
    if graph is not None:
        t_use = time.perf_counter()
        truth = None
        try:
            truth, evidence = decide_on_graph(graph, session.net, formula, deadline)
            why = (f"the partial graph ({graph.n:,} markings stored, {graph.expanded:,} expanded) does not settle it: "
                   f"{graph.explorer.stopped or 'time limit'}")
        except _TimeUp:
            session.graph_use_s = time.perf_counter() - t_use
            return PropertyResult(prop.id, Verdict.UNKNOWN, "ctl-explicit", time.perf_counter() - t0,
                                  reason=f"time limit while evaluating the formula on the graph of {graph.n:,} "
                                         "markings")
        except _NoRoom as exc:
            why = str(exc)
        except _Disagree as exc:  # pragma: no cover - the re-checks guard against a defect, never seen
            return PropertyResult(prop.id, Verdict.UNKNOWN, "ctl-explicit", time.perf_counter() - t0,
                                  reason=f"not answered: {exc}")
        session.graph_use_s = time.perf_counter() - t_use
        if truth is not None:
            return PropertyResult(prop.id, Verdict.TRUE if truth else Verdict.FALSE, "ctl-explicit",
                                  time.perf_counter() - t0, evidence)
        del graph
    ex = session.explorer()
    # a graph over the store (kept by the session for the next property) holds its share of the memory limit: the
    # reachability questions get what it leaves, halved (a session's store and its reduced net's may both fill theirs)
    room = Graph.spare_bytes(ex, work=0) // 2 if ex.reserve_per_row else None
    local = _Local(session, deadline, room)
    value = local.value(formula, session.net.initial, ())
    secs = time.perf_counter() - t0
    if value is None:
        return PropertyResult(prop.id, Verdict.UNKNOWN, "ctl", secs,
                              reason=f"{why}; at the initial marking: {local.why or 'not decided'}")
    return PropertyResult(prop.id, Verdict.TRUE if value else Verdict.FALSE, "ctl-local", secs,
                          Evidence("composite", f"decided at the initial marking from {len(local.parts)} "
                                   "reachability answer(s) and one-step successors, each re-checked",
                                   certificate={"parts": local.parts}))


class _Local:
    """Three-valued evaluation at one marking without the graph (see module doc, step 2)."""

    def __init__(self, session, deadline: float, max_bytes: int | None = None) -> None:
        self.session = session
        self.deadline = deadline
        #: None: the questions are asked in the session; else each in a session of its own within these bytes
        self.max_bytes = max_bytes
        self.parts: list[dict[str, Any]] = []
        self.why = ""

    def value(self, f: Ctl, m: tuple[int, ...], path: tuple[str, ...]) -> bool | None:
        net = self.session.net
        if time.perf_counter() >= self.deadline:
            self.why = self.why or "time limit"
            return None
        if isinstance(f, Atom):
            return bind(f.formula, net).holds(m)
        if isinstance(f, CtlNot):
            v = self.value(f.arg, m, path)
            return None if v is None else not v
        if isinstance(f, CtlBool):
            unknown = False
            for a in f.args:
                v = self.value(a, m, path)
                if v is None:
                    unknown = True
                elif v == (f.op == "or"):
                    return v
            return None if unknown else f.op == "and"
        if f.op == "X":
            return self._next(f, m, path)
        if (f.path, f.op) in (("E", "F"), ("A", "G")) and state_formula(f.args[0]) is not None:
            return self._reach(f, m, path)
        self.why = self.why or f"{f.path} {f.op} over {'a temporal operand' if f.op in 'FG' else 'until'} needs the graph"
        return None

    def _next(self, f: Temporal, m: tuple[int, ...], path: tuple[str, ...]) -> bool | None:
        from pnrd_formal.petri.firing import enabled_indices, fire_index

        net = self.session.net
        unknown = False
        want = f.path == "E"  # E X: some successor satisfies; A X: none violates
        for j in enabled_indices(net, m):
            v = self.value(f.args[0], fire_index(net, m, j), path + (net.transitions[j],))
            if v is None:
                unknown = True
            elif v == want:
                return want
        return None if unknown else not want

    def _reach(self, f: Temporal, m: tuple[int, ...], path: tuple[str, ...]) -> bool | None:
        net = self.session.net
        at_start = m == tuple(net.initial)
        if self.max_bytes is None:
            start = self.session if at_start else self.session.at(m)
        elif self.max_bytes < _LOCAL_MIN_BYTES:
            self.why = self.why or (f"the graph leaves {self.max_bytes:,} bytes of the memory limit to a reachability "
                                    "question")
            return None
        else:  # a session of the same kind (the portfolio's, which imports this module) within the bytes left
            start = type(self.session)(net if at_start else net.with_initial(m), max_states=self.session.max_states,
                                       max_bytes=self.max_bytes)
        quant = Quantifier.EF if f.path == "E" else Quantifier.AG
        body = state_formula(f.args[0])
        r = start.check_formula("part", Formula(quant, body), timeout=max(0.01, self.deadline - time.perf_counter()))
        if r.verdict == Verdict.UNKNOWN:
            self.why = self.why or f"{quant.value} {state_text(body)}: {r.reason}"
            return None
        self.parts.append({"after": list(path), "question": f"{quant.value} {state_text(body)}",
                           "verdict": r.verdict.value, "method": r.method, "evidence": r.evidence.to_json()})
        return r.verdict == Verdict.TRUE
