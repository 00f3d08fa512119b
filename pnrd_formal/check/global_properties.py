"""The contest's global properties: ReachabilityDeadlock, QuasiLiveness, StableMarking, Liveness, OneSafe.

Each is one examination of the Model Checking Contest, answered ``FORMULA <name> TRUE|FALSE``
(the contest's definitions, ``GenericPropertiesDefinition.xml`` and its rules):

* **ReachabilityDeadlock**: some reachable marking enables no transition (E F deadlock);
* **QuasiLiveness**: every transition fires from some reachable marking;
* **StableMarking**: some place holds the same number of tokens in every reachable marking;
* **Liveness**: every transition is live -- from every reachable marking, some marking
  enabling it is reachable (A G E F fireable(t) for every t);
* **OneSafe**: no reachable marking puts two tokens in a place.

The evidence is the checker's standard: every TRUE/FALSE is backed by firing sequences
replayed on the kernel (a deadlock reached; a marking with two tokens in a place; one
sequence per transition that enables it; one per place that changes it), by the
reachability portfolio's re-checked answers (exhaustion, Farkas certificates, inductive
invariants) for each part, by a complete exploration, or, for Liveness, by the strongly
connected components of the complete graph (re-checked against scipy's): the net is live
iff every bottom component enables every transition. Structural shortcuts carry their own
checkable certificate: a transition without input and inhibitor arcs is enabled in every
marking (no deadlock); a place no transition changes is stable; a P-semiflow y with
y·m0 < 2·y_p bounds place p by 1. Anything else is UNKNOWN with the reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from pnrd_formal.check.formula import (
    BoolOp, Compare, Deadlock, Fireable, Formula, IntConst, Not, Quantifier, StateFormula, TokensCount, bind,
    holds_many,
)
from pnrd_formal.check.place_bounds import check_cover
from pnrd_formal.check.properties import Property
from pnrd_formal.check.result import Evidence, PropertyResult, Verdict
from pnrd_formal.errors import InputError
from pnrd_formal.limits import (
    ONE_SAFE_SEMIFLOW_PLACES, ONE_SAFE_SEMIFLOW_ROWS, WALK_MAX_BYTES, WITNESS_NAMES_LISTED,
)

#: the examinations answered here, by the contest's names
EXAMINATIONS = ("ReachabilityDeadlock", "QuasiLiveness", "StableMarking", "Liveness", "OneSafe")

#: share of an examination's time the shared exploration may take before the per-part questions
_EXPLORE_SHARE = 0.5
#: targets the best-first search of :meth:`_Run.chase` looks for at once (one disjunction)
_CHASE_BATCH = 32



def check_global(session, examination: str, *, timeout: float) -> PropertyResult:
    """Answer one global property on the session's net within ``timeout`` seconds (see module doc)."""
    from pnrd_formal.check.explicit import _warm

    if examination not in EXAMINATIONS:
        raise InputError(f"unknown global property {examination!r} (choose from {', '.join(EXAMINATIONS)})")
    _warm()  # compiling (or loading) the kernels is not part of the time limit (the graph's: Session.graph)
    t0 = time.perf_counter()
    run = _Run(session, examination, t0 + timeout)
    verdict, method, evidence, reason = getattr(run, "_" + examination)()
    return PropertyResult(examination, verdict, method, time.perf_counter() - t0, evidence, reason)


def _tokens(i_name: str) -> TokensCount:
    return TokensCount((i_name,))


class _Run:
    """One examination's state: the session, its deadline, the parts proved so far."""

    def __init__(self, session, name: str, deadline: float) -> None:
        self.session = session
        self.net = session.net
        self.name = name
        self.deadline = deadline
        self.started = time.perf_counter()
        self.reasons: list[str] = []

    # -- helpers -----------------------------------------------------------------------------

    def left(self) -> float:
        return self.deadline - time.perf_counter()

    def explore(self, share: float = _EXPLORE_SHARE):
        """Run the shared exploration for ``share`` of the time left; return the explorer."""
        ex = self.session.explorer()
        ex.exhaust(time.perf_counter() + max(0.0, self.left()) * share)
        return ex

    def reach(self, target: StateFormula, timeout: float, method: str = "auto") -> PropertyResult:
        """Is ``target`` reachable? The portfolio's answer to E F target (or one method's)."""
        from pnrd_formal.check.portfolio import check_property

        return check_property(self.session, Property(self.name, Formula(Quantifier.EF, target)), method=method,
                              timeout=max(0.01, min(timeout, self.left())))

    def unknown(self, why: str) -> tuple:
        return Verdict.UNKNOWN, "global", Evidence("none", ""), "; ".join([*self.reasons, why])

    def replayed(self, trace: tuple[str, ...], target: StateFormula) -> bool:
        """Replay ``trace`` on the kernel and evaluate ``target`` at its end exactly (the second path)."""
        from pnrd_formal.check.certificate import check_trace

        ok, _ = check_trace(self.net, self.net.initial, trace, bind(target, self.net))
        return ok

    def witnesses(self, found: dict[str, tuple[str, ...]], what: str) -> Evidence:
        listed: dict[str, list[str]] = {}
        names = 0
        for k, tr in found.items():
            names += len(tr)
            if names > WITNESS_NAMES_LISTED:
                break
            listed[k] = list(tr)
        return Evidence("composite", f"{len(found):,} firing sequence(s), one {what}, each replayed on the kernel",
                        certificate={"witnesses": listed, "listed": len(listed), "total": len(found)})

    # -- ReachabilityDeadlock ----------------------------------------------------------------

    def _ReachabilityDeadlock(self) -> tuple:
        net = self.net
        free = next((j for j in range(len(net.transitions)) if not net.pre_arcs[j] and not net.inhibitor_arcs[j]),
                    None)
        if free is not None:  # enabled in every marking, by the firing rule itself
            t = net.transitions[free]
            return Verdict.FALSE, "structural", Evidence(
                "structural", f"transition {t} has no input place and no inhibitor arc: enabled in every marking",
                certificate={"always_enabled": t}), ""
        cover = self.safe_cover(self.left() * 0.2) if max(net.initial, default=0) <= 1 else None
        if cover is not None:  # one LP refutes every deadlock of a safe net (or says nothing, quickly)
            got = self.deadlock_free_safe(cover)
            if got is not None:
                return got
        r = self.reach(Deadlock(), self.left() * (0.6 if cover is not None else 1.0))
        if r.verdict == Verdict.UNKNOWN and cover is not None and self.left() > 0:
            got = self.deadlock_by_search()
            if got is not None:
                return got
        return r.verdict, r.method, r.evidence, r.reason

    def deadlock_by_search(self) -> tuple | None:
        """A deadlock of a safe net, by the best-first search towards its linear form (the rows of
        :meth:`deadlock_free_safe`, one conjunction: the guided search's target), or None. Every transition with
        unit inputs and no inhibitor is disabled there; the found marking is checked to be a deadlock by the
        kernel's replay (a transition with other arcs may still be enabled: then nothing is claimed)."""
        from pnrd_formal.check.best_first import search

        target = BoolOp("and", tuple(_disabled_rows(self.net)))
        ans = search(self.net, bind(target, self.net), deadline=self.deadline,
                     max_bytes=self.session.limits.max_bytes)
        if ans.answer.value != "reachable":
            self.reasons.append(f"best-first towards the safe net's deadlock rows: {ans.reason}")
            return None
        trace = ans.evidence.trace
        if not self.replayed(trace, Deadlock()):
            self.reasons.append("best-first: the marking it found enables a transition (not a deadlock)")
            return None
        return Verdict.TRUE, ans.method, Evidence(
            "trace", f"a deadlock, {len(trace)} firing(s) found by the best-first search towards the rows every "
            "deadlock of this safe net meets, replayed on the kernel (no transition enabled at its end)", trace), ""

    def safe_cover(self, seconds: float) -> list[dict[str, int]] | None:
        """Vectors proving every place holds at most one token: P-semiflows (exact, from the net's Farkas table) or
        else sub-invariants from one LP (:func:`pnrd_formal.check.place_bounds.bound_cover`), or None (the reason kept).
        """
        from pnrd_formal.check.place_bounds import bound_cover

        net = self.net
        if len(net.places) <= ONE_SAFE_SEMIFLOW_PLACES:
            cover = one_safe_by_semiflows(net)
            if cover is not None:
                return cover
        cover, why = bound_cover(net, 1, deadline=time.perf_counter() + max(0.0, seconds))
        if cover is None:
            self.reasons.append(f"no cover of the places by 1: {why}")
        return cover

    def deadlock_free_safe(self, cover: list[dict[str, Any]]) -> tuple | None:
        """No deadlock in a net whose places hold at most one token: one linear system, one Farkas certificate.

        With every place bounded by 1 (the semiflow cover, re-checked), a transition t whose
        input arcs all weigh 1 and which has no inhibitor arc is disabled exactly when
        Σ_{p ∈ •t} m(p) ≤ |•t| − 1. A deadlock disables them all, so it lies in the polyhedron
        R of those rows and m ≤ 1 (the other transitions add no row: R only grows). R
        unreachable by the state equation (a Farkas certificate re-checked exactly against R,
        derived again from its formula) leaves no deadlock reachable.
        """
        net = self.net
        ok, why = check_cover(net, cover, 1)
        if not ok:  # pragma: no cover - built to pass
            self.reasons.append(f"cover rejected: {why}")
            return None
        rows = _disabled_rows(net) + [Compare("le", _tokens(p), IntConst(1)) for p in net.places]
        ans = self.session.run("state-equation", bind(BoolOp("and", tuple(rows)), net), self.deadline)
        if ans.answer.value != "unreachable":
            self.reasons.append(f"the safe-net deadlock relaxation: {ans.reason or 'reachable'}")
            return None
        return Verdict.FALSE, ans.method, Evidence(
            "farkas", f"every place holds at most one token ({len(cover)} sub-invariant(s) y ≥ 0 with y·Δ ≤ 0, "
            "re-checked), so a deadlock "
            f"satisfies {len(rows) - len(net.places):,} linear rows (one per transition with unit inputs and no "
            "inhibitor: the sum of its inputs is below their number); that system is unreachable by the state "
            "equation (Farkas certificate re-checked exactly)",
            certificate={"sub_invariants": cover, "rows": len(rows), **dict(ans.evidence.certificate)}), ""

    def walks(self, seconds: float):
        """Random walks (:func:`pnrd_formal.check.walk.walks`) for ``seconds``: ``(rows, via, n)`` per walk."""
        from pnrd_formal.check.walk import walks

        limit = min(self.session.limits.max_bytes, WALK_MAX_BYTES)
        for rows, via, _, n in walks(self.net, deadline=time.perf_counter() + max(0.0, seconds), max_bytes=limit):
            yield rows, via, n

    def chase(self, targets: dict[str, StateFormula], seen: "_Witnesses", seconds: float,
              then: dict[str, int] | None = None,
              sees: Callable[[np.ndarray, np.ndarray], list[str]] | None = None) -> str:
        """Targeted search for the keys random walks missed: best-first search towards their disjunction.

        Batches of :data:`_CHASE_BATCH` targets at a time. Every marking the search expands, and
        the one it ends at, is shown to ``sees`` (marking, enabled transitions -> the keys it
        settles; without it, a key settles where its target holds at the end), so one search
        settles whatever it passes by, not only its goal; it stops when its batch is settled.
        Each key gets the firing sequence to the marking that settles it (``then``: key -> a
        transition index appended, QuasiLiveness' firing itself), kept like a walk's and replayed
        on the kernel with the others (:meth:`_Witnesses.build`). Returns why keys are left.
        """
        from pnrd_formal.check.best_first import search

        from pnrd_formal.petri.firing import enabled_indices, fire_sequence

        net = self.net
        end = time.perf_counter() + max(0.0, seconds)
        left = [k for k in targets if k not in seen]
        why = ""

        def settle(k: str, idx: list[int]) -> None:
            via = np.array([-1, *idx, *([then[k]] if then else [])], dtype=np.int64)
            seen.in_walk(k, seen.walk(via, len(via)), len(via) - 1)

        while left and time.perf_counter() < end:
            batch = left[:_CHASE_BATCH]
            want, open_ = set(left), set(batch)

            def visit(m: np.ndarray, moves: np.ndarray, path) -> bool:
                got = [k for k in sees(m, moves) if k in want] if sees is not None else []
                if got:
                    idx = path()
                    for k in got:
                        settle(k, idx)
                        want.discard(k)
                        open_.discard(k)
                return not open_

            goal = bind(BoolOp("or", tuple(targets[k] for k in batch)) if len(batch) > 1 else targets[batch[0]], net)
            share = (end - time.perf_counter()) / max(1, -(-len(left) // _CHASE_BATCH))
            ans = search(net, goal, deadline=time.perf_counter() + share,
                         max_bytes=min(self.session.limits.max_bytes, WALK_MAX_BYTES * 8), visit=visit)
            if ans.answer.value == "reachable":  # the markings before its end were expanded, so shown already
                idx = [net.transition_index(t) for t in ans.evidence.trace]
                m = tuple(fire_sequence(net, net.initial, ans.evidence.trace))
                got = sees(np.array(m, dtype=np.int64), np.array(enabled_indices(net, m), dtype=np.int64)) \
                    if sees is not None else [k for k in want if bind(targets[k], net).holds(m)]
                for k in got:
                    if k in want:
                        settle(k, idx)
            elif open_:  # the batch not settled: its keys go to the back of the line
                why = f"best-first search: {ans.reason}"
                rest = [k for k in left if k not in seen]
                left = rest[len(batch):] + rest[:len(batch)] if len(rest) > len(batch) else rest
                if len(rest) <= len(batch):
                    break
                continue
            left = [k for k in left if k not in seen]
        return why or ("time limit" if left else "")

    def prove_each(self, targets: list[tuple[str, StateFormula]], what: str) -> tuple[list[dict[str, Any]] | None, str]:
        """Prove every target unreachable with the state equation (its LP kept for the net in the session's memo).

        Returns the certificates, one per target, or None with the first target left open.
        """
        certs = []
        for key, f in targets:
            if self.left() <= 0:
                return None, f"time limit after {len(certs):,} of {len(targets):,} {what}"
            ans = self.session.run("state-equation", bind(f, self.net), self.deadline)
            if ans.answer.value != "unreachable":
                return None, f"{what} {key}: {ans.reason or 'reachable'}"
            certs.append({"for": key, "method": ans.method, **ans.evidence.to_json()})
        return certs, ""

    def siphon_holds(self, net, siphon: list[str], dead: str) -> bool:
        """Re-check the siphon at ``net``'s initial marking (:func:`check_siphon`); a failure is kept as a reason."""
        ok, why = check_siphon(net, siphon, [dead])
        if not ok:  # pragma: no cover - built to pass: never answer on a certificate that fails
            self.reasons.append(f"siphon rejected: {why}")
        return ok

    def dead_by_siphon(self, found: set[str]) -> tuple | None:
        """A transition never enabled, from the largest siphon empty at the start (re-checked), or None."""
        siphon, dead = empty_siphon(self.net)
        dead = [t for t in dead if t not in found]  # one that fired is no counter-example (and cannot be dead)
        if not dead:
            return None
        if not self.siphon_holds(self.net, siphon, dead[0]):
            return None
        return Verdict.FALSE, "structural", Evidence(
            "structural", f"the places {_listed(siphon)} "
            f"form a siphon empty at the start: it stays empty, so {dead[0]} (an input in it) never fires "
            "(re-checked: every transition that outputs into it takes from it)",
            certificate={"siphon": siphon, "never_fires": dead[0], "dead_transitions": len(dead)}), ""

    # -- OneSafe -------------------------------------------------------------------------------

    def _OneSafe(self) -> tuple:
        net = self.net
        if not net.places:
            return Verdict.TRUE, "structural", Evidence("structural", "the net has no place"), ""
        two = BoolOp("or", tuple(Compare("ge", _tokens(p), IntConst(2)) for p in net.places))
        if max(net.initial) >= 2:
            return Verdict.FALSE, "explicit", Evidence("trace", "the initial marking has two tokens in a place "
                                                       "(empty firing sequence)"), ""
        cert = self.safe_cover(self.left() * 0.3)
        if cert is not None:
            ok, why = check_cover(net, cert, 1)
            if ok:
                return Verdict.TRUE, "structural", Evidence(
                    "structural", f"{len(cert)} sub-invariant(s) y ≥ 0 (y·Δ_t ≤ 0 for every t: no firing increases "
                    "y·m) with y·m0 < 2·y_p cover every place (re-checked exactly)",
                    certificate={"sub_invariants": cert}), ""
            self.reasons.append(f"cover rejected: {why}")  # pragma: no cover - built to pass
        ex = self.explore(0.4)
        hit = ex.find(bind(two, net), time.perf_counter())  # only the rows stored: no exploration here
        if hit is not None:
            trace = ex.trace(hit)
            if self.replayed(trace, two):
                return Verdict.FALSE, "explicit", Evidence(
                    "trace", f"a marking with two tokens in a place, {len(trace)} firing(s) replayed on the kernel",
                    trace), ""
        if ex.complete:
            return Verdict.TRUE, "explicit", Evidence(
                "exhaustive", f"all {ex.count:,} reachable markings visited; none has two tokens in a place",
                certificate={"states": ex.count}), ""
        r = self.reach(two, self.left() * 0.3, method="walk")
        if r.verdict == Verdict.TRUE:
            return Verdict.FALSE, r.method, r.evidence, ""
        certs, why = self.prove_each([(p, Compare("ge", _tokens(p), IntConst(2))) for p in net.places], "place")
        if certs is not None:
            return Verdict.TRUE, "state-equation", Evidence(
                "farkas", f"for each of the {len(certs):,} places, two tokens proved unreachable by the state "
                "equation (Farkas certificates re-checked exactly)", certificate={"places": certs}), ""
        return self.unknown(f"no place seen with 2 tokens; not proved for every place: {why}")

    # -- QuasiLiveness ---------------------------------------------------------------------

    def _fired(self, ex) -> dict[str, int]:
        """Transitions fired in the explored part: the first row that fires each."""
        return {self.net.transitions[j]: row for j, row in enumerate(ex.first.tolist()) if row >= 0}

    def _QuasiLiveness(self) -> tuple:
        net = self.net
        ex = self.explore(0.2)
        seen = _Witnesses(self.net, ex)
        for t, row in self._fired(ex).items():
            seen.at_row(t, row)
        rest = [t for t in net.transitions if t not in seen]
        if rest and ex.complete:
            t = rest[0]
            return Verdict.FALSE, "explicit", Evidence(
                "exhaustive", f"all {ex.count:,} reachable markings visited; transition {t} fires in none",
                certificate={"states": ex.count, "never_fired": rest}), ""
        if rest:
            got = self.dead_by_siphon(set(seen.keys()))
            if got is not None:
                return got
        why = "time limit"
        if rest:  # random walks: every transition a walk fires, the walk's firings up to and including it
            want = {net.transition_index(t) for t in rest}
            for _, via, n in self.walks(self.left() * 0.2):
                js, at = np.unique(via[1:n], return_index=True)
                new = [(j, k + 1) for j, k in zip(js.tolist(), at.tolist()) if j in want]
                if new:
                    w = seen.walk(via, n)
                    for j, k in new:
                        want.discard(j)
                        seen.in_walk(net.transitions[j], w, k)
                if not want:
                    break
            rest = [t for t in rest if t not in seen]
        if rest:  # the ones the walks missed: a search towards them
            names = net.transitions
            why = self.chase({t: Fireable((t,)) for t in rest}, seen, self.left() * 0.8,
                             then={t: net.transition_index(t) for t in rest},
                             sees=lambda m, moves: [names[j] for j in moves.tolist()]) or why
            rest = [t for t in rest if t not in seen]
        for t in rest:
            if self.left() <= 0:
                break
            ans = self.session.run("state-equation", bind(Fireable((t,)), net), self.deadline)
            if ans.answer.value == "unreachable":
                return Verdict.FALSE, ans.method, Evidence(
                    ans.evidence.kind, f"transition {t} is never enabled: {ans.evidence.summary}", (),
                    {"never_enabled": t, **dict(ans.evidence.certificate)}), ""
            why = ans.reason or why
        if rest:
            return self.unknown(f"{len(rest):,} transition(s) neither fired nor proved dead: {why}")
        # the witnesses, fired on the kernel: each row's sequence then the transition; each walk up to it
        built = seen.build(self.deadline, then={t: t for t in seen.keys() if seen.is_row(t)})
        if isinstance(built, str):
            return self.unknown(built)
        return Verdict.TRUE, "explicit", self.witnesses(built, "per transition, ending in it"), ""

    # -- StableMarking -------------------------------------------------------------------------

    def _StableMarking(self) -> tuple:
        net = self.net
        m0 = tuple(net.initial)
        changes = {i for d in net.deltas() for i, _ in d}
        still = next((i for i in range(len(net.places)) if i not in changes), None)
        if still is not None:
            p = net.places[still]
            return Verdict.TRUE, "structural", Evidence(
                "structural", f"no transition changes place {p} (every net change on it is 0): it keeps its "
                f"{m0[still]} token(s)", certificate={"stable_place": p}), ""
        ex = self.explore(0.2)
        seen = _Witnesses(self.net, ex)
        for i, r in enumerate(ex.first_changes(self.deadline).tolist()):
            if r >= 0:
                seen.at_row(net.places[i], int(r))
        rest = [p for p in net.places if p not in seen]
        if ex.complete and rest:
            return Verdict.TRUE, "explicit", Evidence(
                "exhaustive", f"all {ex.count:,} reachable markings visited; place {rest[0]} keeps "
                f"{m0[net.place_index(rest[0])]} token(s) in every one", certificate={"states": ex.count,
                                                                                     "stable_place": rest[0]}), ""

        def change(p: str) -> StateFormula:
            return Not(Compare("eq", _tokens(p), IntConst(m0[net.place_index(p)])))

        if rest:  # random walks: every place a walk changes, the walk's firings up to there
            want = np.array([net.place_index(p) for p in rest], dtype=np.int64)
            start = np.array(m0, dtype=np.int64)[want]
            for walk_rows, via, n in self.walks(self.left() * 0.2):
                differs = walk_rows[:n][:, want] != start
                hit = differs.any(axis=0)
                if hit.any():
                    w = seen.walk(via, n)
                    for c in np.flatnonzero(hit).tolist():
                        seen.in_walk(net.places[int(want[c])], w, int(np.argmax(differs[:, c])))
                keep = ~hit
                want, start = want[keep], start[keep]
                if not want.size:
                    break
            rest = [p for p in net.places if p not in seen]
        why = "time limit"
        if rest:  # the ones the walks missed: a search towards a change of each
            start = np.array(m0, dtype=np.int64)
            why = self.chase({p: change(p) for p in rest}, seen, self.left() * 0.8,
                             sees=lambda m, moves: [net.places[i] for i in np.flatnonzero(m != start).tolist()]) or why
            rest = [p for p in net.places if p not in seen]
        for p in list(rest):
            if self.left() <= 0:
                break
            certs, why = self.prove_each([(p, change(p))], "place")
            if certs is not None:
                return Verdict.TRUE, "state-equation", Evidence(
                    "farkas", f"place {p} never changes: both directions proved unreachable by the state equation "
                    "(Farkas certificates re-checked exactly)", certificate={"stable_place": p, "proof": certs[0]}), ""
        if rest:
            return self.unknown(f"{len(rest):,} place(s) neither seen to change nor proved stable: {why}")
        built = seen.build(self.deadline, changes=m0)
        if isinstance(built, str):
            return self.unknown(built)
        return Verdict.FALSE, "explicit", self.witnesses(built, "per place, to a marking that changes it"), ""

    # -- Liveness ------------------------------------------------------------------------------

    def _Liveness(self) -> tuple:
        net = self.net
        if not net.transitions:
            return Verdict.TRUE, "structural", Evidence("structural", "the net has no transition"), ""
        ex = self.explore(0.4)
        dead_rows = np.flatnonzero(ex.dead_flags())
        if dead_rows.size:
            trace = ex.trace(int(dead_rows[0]))
            if self.replayed(trace, Deadlock()):
                return Verdict.FALSE, "explicit", Evidence(
                    "trace", f"a deadlock is reachable ({len(trace)} firing(s), replayed on the kernel): no transition "
                    "is live", trace), ""
        got = self.dead_by_siphon(set(self._fired(ex))) if not ex.complete else None
        if got is not None:
            return got
        if not ex.complete:  # a transition dead later, or a deadlock deeper than the exploration
            got = self.dead_later(ex, self.left() * 0.15)
            if got is not None:
                return got
            r = self.reach(Deadlock(), self.left() * 0.3, method="walk")
            if r.verdict == Verdict.TRUE:
                return Verdict.FALSE, r.method, Evidence(
                    r.evidence.kind, f"a deadlock is reachable: {r.evidence.summary}", r.evidence.trace,
                    r.evidence.certificate), ""
        graph, why = self.session.graph(self.deadline)
        if graph is not None:
            return self._live_on(graph)
        return self.unknown(f"liveness needs the complete graph: {why}")

    def dead_later(self, ex, seconds: float) -> tuple | None:
        """A transition dead after some firing sequence (so not live), from a siphon empty there, or None.

        The markings tried: the exploration's last stored one (the deepest) and the end of each
        random walk for ``seconds``. At each, the places that may still be marked are closed
        forward (:func:`empty_siphon`); a transition reading the rest never fires again. The
        sequence is replayed on the kernel to that marking and the siphon re-checked there.
        """
        from pnrd_formal.petri.firing import fire_sequence

        net = self.net

        def at(trace: tuple[str, ...]) -> tuple | None:
            m = tuple(fire_sequence(net, net.initial, trace))  # the kernel's marking, not the search's
            siphon, dead = empty_siphon(net, m)
            if not dead:
                return None
            if not self.siphon_holds(net.with_initial(m), siphon, dead[0]):
                return None
            return Verdict.FALSE, "structural", Evidence(
                "trace", f"after {len(trace)} firing(s) (replayed on the kernel) the places {_listed(siphon)} "
                "form an empty siphon: it stays empty, so "
                f"{dead[0]} (an input in it) never fires again: it is not live (re-checked: every transition that "
                "outputs into the siphon takes from it)", trace,
                {"siphon": siphon, "never_fires_again": dead[0], "dead_transitions": len(dead)}), ""

        if ex.count > 1:
            got = at(ex.trace(ex.count - 1))
            if got is not None:
                return got
        for _, via, n in self.walks(seconds):
            if n > 1:
                got = at(tuple(net.transitions[int(j)] for j in via[1:n]))
                if got is not None:
                    return got
        return None

    def _live_on(self, graph) -> tuple:
        from pnrd_formal.check.graph_certificate import check_components

        net = self.net
        comp, ncomp = graph.components()
        ok, why = check_components(graph, comp, ncomp)
        if not ok:  # pragma: no cover - two independent algorithms disagree: never answer
            return self.unknown(f"components rejected: {why}")
        bottom = graph.bottom(comp, ncomp)
        rows = np.flatnonzero(bottom[comp])
        ex = graph.explorer
        from pnrd_formal.check.graph import Graph

        cols = ex.columns(0, graph.n, max_cache_bytes=Graph.spare_bytes(ex) // 2)  # within what the graph leaves
        members = comp[rows]
        for j, t in enumerate(net.transitions):
            if self.left() <= 0:
                return self.unknown(f"time limit while looking for each transition in the bottom components "
                                    f"({j:,} of {len(net.transitions):,} done)")
            on = holds_many(bind(Fireable((t,)), net), cols, graph.dead)[rows]
            covered = np.zeros(ncomp, dtype=bool)
            covered[members[on]] = True
            missing = np.flatnonzero(bottom & ~covered)
            if missing.size:
                c = int(missing[0])
                row = int(rows[np.flatnonzero(members == c)[0]])
                trace = ex.trace(row)
                size = int(np.count_nonzero(comp == c))
                return Verdict.FALSE, "explicit", Evidence(
                    "trace", f"a bottom component of {size:,} marking(s), reached by {len(trace)} firing(s) replayed "
                    f"on the kernel, never enables {t}: {t} is not live (components re-checked against scipy)",
                    trace, {"states": graph.n, "bottom_component_size": size, "not_live": t}), ""
        k = int(np.count_nonzero(bottom))
        return Verdict.TRUE, "explicit", Evidence(
            "exhaustive", f"complete graph of {graph.n:,} markings: each of its {k:,} bottom component(s) enables every "
            f"one of the {len(net.transitions):,} transitions (components re-checked against scipy)",
            certificate={"states": graph.n, "edges": graph.edges, "components": ncomp, "bottom_components": k}), ""


def _listed(places: list[str]) -> str:
    """The first five places and how many there are, for an evidence's summary."""
    return f"{', '.join(places[:5])}{' ...' if len(places) > 5 else ''} ({len(places):,})"


def _disabled_rows(net) -> list[StateFormula]:
    """For each transition with unit input arcs and no inhibitor arc, Σ_{•t} m ≤ |•t| − 1: where every place holds
    at most one token, exactly the markings that do not enable it."""
    rows: list[StateFormula] = []
    for j in range(len(net.transitions)):
        pre = net.pre_arcs[j]
        if pre and not net.inhibitor_arcs[j] and all(w == 1 for _, w in pre):
            rows.append(Compare("le", TokensCount(tuple(net.places[i] for i, _ in pre)), IntConst(len(pre) - 1)))
    return rows


# -- OneSafe from P-semiflows -------------------------------------------------------------------


def one_safe_by_semiflows(net, *, limit: int | None = None) -> list[dict[str, Any]] | None:
    """P-semiflows y (y ≥ 0, y·C = 0) covering every place p with y·m0 < 2·y_p, or None.

    Every reachable m has y·m = y·m0, so y_p·m(p) ≤ y·m0 < 2·y_p: at most one token in p.
    """
    from pnrd_formal.petri.structure import p_semiflows

    try:
        flows = p_semiflows(net, limit=limit or ONE_SAFE_SEMIFLOW_ROWS)
    except Exception:  # noqa: BLE001 - a semiflow computation past its limit: no certificate
        return None
    vectors = getattr(flows, "vectors", None)
    if vectors is None:
        return None
    m0 = net.initial
    need = set(range(len(net.places)))
    chosen: list[dict[str, Any]] = []
    for y in vectors:
        total = sum(int(c) * int(m0[i]) for i, c in enumerate(y) if c)
        covers = {i for i, c in enumerate(y) if c and total < 2 * int(c)} & need
        if covers:
            chosen.append({net.places[i]: int(c) for i, c in enumerate(y) if c})
            need -= covers
        if not need:
            return chosen
    return None


# -- dead transitions from the empty siphon ---------------------------------------------------


def empty_siphon(net, marking=None) -> tuple[list[str], list[str]]:
    """The largest siphon empty at the start (or at ``marking``) and the transitions reading it (never fired from
    there), by the forward closure of the places that may be marked (:func:`pnrd_formal.petri.structure.markable`)."""
    from pnrd_formal.petri.structure import markable

    m = net.initial if marking is None else marking

    n_t = len(net.transitions)
    pre = {j: [i for i, _ in net.pre_arcs[j]] for j in range(n_t)}
    post = {j: [i for i, _ in net.post_arcs[j]] for j in range(n_t)}
    cons: dict[int, list[int]] = {}
    for j, ins in pre.items():
        for i in ins:
            cons.setdefault(i, []).append(j)
    marked, fire = markable((i for i, v in enumerate(m) if v > 0), pre, post, cons)
    siphon = [net.places[i] for i in range(len(net.places)) if i not in marked]
    return siphon, [net.transitions[j] for j in range(n_t) if j not in fire]


def check_siphon(net, siphon: list[str], dead: list[str]) -> tuple[bool, str]:
    """Re-check that ``siphon`` is a siphon empty at the start and that every ``dead`` transition reads it.

    A siphon: every transition that puts a token into it takes one from it. Empty at the start,
    it stays empty (no transition can add the first token), so a transition with an input place
    in it is never enabled. Inhibitor arcs only forbid firings: the argument holds with them.
    """
    try:
        s = {net.place_index(p) for p in siphon}
        ts = [net.transition_index(t) for t in dead]
    except Exception as exc:  # noqa: BLE001 - a name not in the net: the certificate is not about it
        return False, str(exc)
    if any(net.initial[i] for i in s):
        return False, "a place of the siphon is marked at the start"
    for j in range(len(net.transitions)):
        if any(i in s for i, _ in net.post_arcs[j]) and not any(i in s for i, _ in net.pre_arcs[j]):
            return False, f"{net.transitions[j]} puts a token into the set without taking one from it"
    for j in ts:
        if not any(i in s for i, _ in net.pre_arcs[j]):
            return False, f"{net.transitions[j]} has no input place in the siphon"
    return True, ""


# -- witnesses, built and replayed once ---------------------------------------------------------


class _Witnesses:
    """Firing sequences for many keys (transitions or places), kept as pointers until the answer needs them.

    A key is reached at a stored row of the exploration (its sequence follows the BFS tree's
    parent pointers) or at step k of a random walk (the walk's first k firings). :meth:`build`
    fires them on the kernel: every edge of the tree that some key needs once, in row order
    from the initial marking (each row's marking must be the one its parent's firing gives),
    and every walk once up to the last step a key needs -- shared prefixes are fired once, so
    thousands of witnesses cost about one exploration's depth each, not one replay each.
    """

    def __init__(self, net, ex) -> None:
        self.net = net
        self.ex = ex
        self.rows: dict[str, int] = {}
        self.hits: dict[str, tuple[int, int]] = {}
        self.vias: list[np.ndarray] = []

    def __contains__(self, key: str) -> bool:
        return key in self.rows or key in self.hits

    def keys(self) -> list[str]:
        return [*self.rows, *self.hits]

    def is_row(self, key: str) -> bool:
        return key in self.rows

    def at_row(self, key: str, row: int) -> None:
        self.rows.setdefault(key, row)

    def walk(self, via: np.ndarray, n: int) -> int:
        """Keep a walk's firings (``via[1:n]``, transition indices); return its number."""
        self.vias.append(via[1:n].copy())
        return len(self.vias) - 1

    def in_walk(self, key: str, walk: int, k: int) -> None:
        """``key`` is reached after the first ``k`` firings of walk ``walk``."""
        if key not in self:
            self.hits[key] = (walk, k)

    def build(self, deadline: float, *, then: dict[str, str] | None = None,
              changes: tuple[int, ...] | None = None) -> dict[str, tuple[str, ...]] | str:
        """Fire every witness on the kernel (see class doc); return key -> firing sequence, or why not.

        ``then``: key -> a transition that must be enabled at the key's marking and is appended
        (QuasiLiveness from the exploration). ``changes``: the initial marking, whose tokens in
        the place named by the key must differ at its marking (StableMarking).
        """
        from pnrd_formal.errors import NotEnabled
        from pnrd_formal.petri.firing import fire_index, is_enabled

        net, ex = self.net, self.ex
        out: dict[str, tuple[str, ...]] = {}
        ends: dict[str, tuple[int, ...]] = {}
        if self.rows:
            if ex.marking(0) != tuple(net.initial):
                return "the exploration does not start at the initial marking"
            need: set[int] = set()
            for r in self.rows.values():
                while r > 0 and r not in need:
                    need.add(r)
                    r = int(ex.parent[r])
            label: dict[int, int] = {}
            for r in sorted(need):  # parents come first: rows are numbered in BFS order
                if time.perf_counter() >= deadline:
                    return f"time limit while firing the witnesses ({len(label):,} of {len(need):,} steps)"
                j = ex.transition_between(ex.marking(int(ex.parent[r])), ex.marking(r))  # fired on the kernel
                if j < 0:
                    return f"stored row {r} is not one firing from its parent"
                label[r] = j
            for key, r in self.rows.items():
                path = []
                while r > 0:
                    path.append(net.transitions[label[r]])
                    r = int(ex.parent[r])
                out[key] = tuple(reversed(path))
                ends[key] = ex.marking(self.rows[key])
        for w, via in enumerate(self.vias):
            keys = [(k, key) for key, (walk, k) in self.hits.items() if walk == w]
            if not keys:
                continue
            last = max(k for k, _ in keys)
            wanted = {k for k, _ in keys}
            m = tuple(net.initial)
            at: dict[int, tuple[int, ...]] = {0: m}  # only the markings a key ends at
            for step in range(last):
                if step % 256 == 0 and time.perf_counter() >= deadline:
                    return "time limit while firing a walk's witnesses"
                try:
                    m = fire_index(net, m, int(via[step]))
                except NotEnabled as exc:
                    return f"walk {w}: {exc}"
                if step + 1 in wanted:
                    at[step + 1] = m
            names = [net.transitions[int(j)] for j in via[:last]]
            for k, key in keys:
                out[key] = tuple(names[:k])
                ends[key] = at[k]
        for key, t in (then or {}).items():
            if not is_enabled(net, ends[key], t):
                return f"{t} is not enabled where its witness ends"
            out[key] = out[key] + (t,)
        if changes is not None:
            for key in out:
                i = net.place_index(key)
                if ends[key][i] == changes[i]:
                    return f"place {key} does not change where its witness ends"
        return out
