"""Answer MCC properties on a net: one method, or the ``auto`` portfolio, within each property's time limit.

Every reachability property is one reachability question (SMPT's shape): EF φ asks whether φ
is reachable, AG φ whether ¬φ is. Each method of the registry (:mod:`pnrd_formal.check.methods`)
answers *reachable* (with a trace replayed on the kernel), *unreachable* (with an exhaustion, a
re-checked Farkas certificate or a re-checked inductive invariant) or *unknown*; the property's
verdict follows from the first definitive answer. UpperBounds properties are answered by
:mod:`pnrd_formal.check.upper_bounds` from the same methods.

``auto`` runs the registry's methods one after the other on slices of the time limit, cheapest
proof first (the registry's order and shares). A method runs only while no earlier one
answered: on a net the explicit search exhausts, the later ones never run. Decision:
sequential, not parallel processes -- the properties of a net share one explicit exploration
(kept in the session's memo), and the folder mode of ``check`` already runs nets in parallel;
a method that runs out of its slice leaves the rest of the time to the next one.

Time: each property has a deadline that bounds everything done for it; a run of N properties
started at ``started`` (before the files were read) also ends by ``started + N * timeout``, so
parsing the net counts against the first property's limit, not on top of the run's; with a
``total`` (``check --timeout``) the whole run ends by ``started + total``, the properties sharing it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any

from pnrd_formal.check import methods
from pnrd_formal.check.formula import Bound, Formula, UpperBound, bind
from pnrd_formal.check.properties import Property
from pnrd_formal.check.result import NO_EVIDENCE, Evidence, PropertyResult, Reach, ReachAnswer, Verdict
from pnrd_formal.errors import InputError
from pnrd_formal.limits import CheckLimits
from pnrd_formal.petri.net import PetriNet

#: the ``--method`` choices (``auto`` and every registered method)
METHODS = methods.CHOICES
#: ``auto`` reduces a net for a property when that removes at least this share of its places and transitions
_REDUCE_FROM = 0.05
#: share of a property's time the reduction may take (it stops where it is at its deadline)
_REDUCE_SHARE = 0.1
#: reductions kept per session (one per distinct set of visible nodes), and steps listed in an evidence
_MAX_REDUCTIONS, _MAX_STEPS_SHOWN = 64, 200


class Session:
    """The state shared by the properties of one net: the limits and each method's memo (the explicit store...)."""

    def __init__(self, net: PetriNet, *, max_states: int | None = None, max_bytes: int | None = None) -> None:
        if net.initial is None:
            raise InputError(f"net {net.name} has no initial marking")
        self.net = net
        base = CheckLimits()
        self.limits = CheckLimits(max_states=base.max_states if max_states is None else max_states,
                                  max_bytes=base.max_bytes if max_bytes is None else max_bytes)
        self.memo: dict[str, Any] = {}
        self._graph = None
        #: seconds the last use of a partial graph took after it was built (so the next one explores less)
        self.graph_use_s = 0.0
        self._reductions: dict[tuple, Any] = {}
        self._red: tuple[tuple, _ReducedRun] | None = None

    @property
    def max_states(self) -> int:
        return self.limits.max_states

    @property
    def max_bytes(self) -> int:
        return self.limits.max_bytes

    def explorer(self):
        """The explicit search of this net (:class:`~pnrd_formal.check.explicit.Explorer`), shared by every use."""
        from pnrd_formal.check.explicit import Explorer

        ex = self.memo.get("explicit")
        if ex is None or ex.net is not self.net:
            ex = self.memo["explicit"] = Explorer(self.net, max_states=self.limits.max_states,
                                                  max_bytes=self.limits.max_bytes)
        return ex

    def graph(self, deadline: float, *, partial: bool = False):
        """The reachability graph (:class:`~pnrd_formal.check.graph.Graph`), explored until ``deadline``: complete,
        or with ``partial`` what the time and the memory allow (half the time left explores, the rest is for the
        edges and the caller).

        Returns ``(graph, "")`` or ``(None, why)``; the exploration resumes where an earlier call stopped.
        """
        from pnrd_formal.check.graph import Graph, warm

        warm()  # compiling (or loading) the graph kernels is not part of any time limit
        g = self._graph
        if g is not None and g.complete:
            return g, ""
        ex = self.explorer()
        if not partial:
            got, why = Graph.build(ex, deadline)
        else:
            behind = ex._succ is not None and ex._succ["row"] < ex.expanded  # the edges not caught up yet
            if not ex.complete and not behind:  # explore for half the time left, less the last use's time
                now = time.perf_counter()
                left = max(0.0, deadline - now)
                Graph.build(ex, now + max(0.0, min(0.5 * left, left - 2 * self.graph_use_s)), partial=True,
                            index=False)
            if g is not None and (g.n, g.expanded) == (ex.count, ex.expanded):
                return g, ""
            got, why = Graph.build(ex, deadline, partial=True, explore=False)
        if got is None:
            return None, why
        self._graph = got
        return got, ""

    def at(self, marking: tuple[int, ...]) -> "Session":
        """A session of the same net and limits started at ``marking``."""
        return Session(self.net.with_initial(marking), max_states=self.limits.max_states,
                       max_bytes=self.limits.max_bytes)

    def check_formula(self, ident: str, formula: Formula, *, timeout: float, method: str = "auto") -> PropertyResult:
        """Answer one EF/AG formula in this session (for callers that hold no property file)."""
        return check_property(self, Property(ident, formula), method=method, timeout=timeout)

    def run(self, method: str, bound: Bound, deadline: float) -> ReachAnswer:
        """Run one registered method on the target ``bound`` until ``deadline`` (a perf_counter instant)."""
        return methods.prove(method, self.net, bound, deadline=deadline, limits=self.limits, memo=self.memo)

    def reduced(self, bound: Bound, deadline: float):
        """The net reduced for the nodes ``bound`` reads (:mod:`pnrd_formal.check.reductions`), with its own memo;
        None when the reduction removes too little to be worth a separate exploration."""
        from pnrd_formal.check.formula import Deadlock, nodes
        from pnrd_formal.check.reductions import reduce_net

        key = (frozenset(bound.place), frozenset(bound.transition),
               any(isinstance(g, Deadlock) for g in nodes(bound.formula)))
        if self._red is not None and self._red[0] == key:
            return self._red[1]
        red = self._reductions.get(key)
        least = max(1, int(_REDUCE_FROM * (len(self.net.places) + len(self.net.transitions))))
        if red is None:
            red = reduce_net(self.net, visible_places=key[0], visible_transitions=key[1], deadlock=key[2],
                             deadline=deadline, min_removed=least)
            if len(self._reductions) < _MAX_REDUCTIONS and not red.stopped.startswith(("time", "not started")):
                self._reductions[key] = red  # a reduction cut short by time may fit in a later, longer slice
        if red.stopped or sum(red.removed) < least:
            return None
        # one reduced net's memo at a time: each may hold an explicit store as large as the memory limit
        self._red = (key, _ReducedRun(red))
        return self._red[1]

    def reach(self, bound: Bound, method: str, deadline: float) -> tuple[ReachAnswer | None, list[str]]:
        """Decide the reachability of ``bound``: the first definitive answer of ``method`` (or of ``auto``'s
        methods in turn, on the net reduced for the property when that removes enough), or None with every
        method's reason."""
        if method == "auto":
            plan = [(m.name, m.share_for(self.net)) for m in methods.METHODS.values() if m.share is not None]
        else:
            methods.get(method)
            plan = [(method, 1.0)]
        red = None
        net, target, memo = self.net, bound, self.memo
        reasons = []
        for k, (name, share) in enumerate(plan):
            left = deadline - time.perf_counter()
            if left <= 0:
                reasons.append(f"{name}: not run (time limit)")
                continue
            if method == "auto" and k == 1:
                # the state equation runs on the whole net (its LP is cheap there); the searches on the reduced one
                red = self.reduced(bound, time.perf_counter() + _REDUCE_SHARE * left)
                if red is not None:
                    net, target, memo = red.reduction.net, red.target(bound), red.memo
                    left = deadline - time.perf_counter()
            ans = methods.prove(name, net, target, deadline=time.perf_counter() + left * share, limits=self.limits,
                                memo=memo)
            if ans.answer != Reach.UNKNOWN and red is not None:
                ans, why = red.lift(self.net, bound, ans)
                if ans is None:
                    reasons.append(f"{name} on the reduced net: {why}")
                    continue
            if ans.answer != Reach.UNKNOWN:
                return ans, reasons
            reasons.append(f"{ans.method}: {ans.reason}")
        return None, reasons


class _ReducedRun:
    """A reduction in use: the reduced net, its memo, and the lifting of its answers to the original net."""

    def __init__(self, reduction) -> None:
        self.reduction = reduction
        self.memo: dict[str, Any] = {}
        self._checked: tuple[bool, str] | None = None

    def target(self, bound: Bound) -> Bound:
        return bind(bound.formula, self.reduction.net)

    def lift(self, net: PetriNet, bound: Bound, ans: ReachAnswer) -> tuple[ReachAnswer | None, str]:
        """The answer on the original net: a witness lifted and replayed there; a proof with the reduction re-checked."""
        import dataclasses

        from pnrd_formal.check.certificate import check_trace
        from pnrd_formal.check.reductions import check_reduction

        red = self.reduction
        summary = red.summary()
        ev = ans.evidence
        if ans.answer == Reach.REACHABLE:
            trace = red.lift(ev.trace)
            ok, why = check_trace(net, net.initial, trace, bound)
            if not ok:
                return None, f"the lifted witness does not replay on the original net: {why}"
            text = f"{ev.summary}; found on the net reduced to {summary['places'][1]:,} places and " \
                   f"{summary['transitions'][1]:,} transitions, lifted to {len(trace)} firing(s) of the original " \
                   "net and replayed there"
            return dataclasses.replace(ans, evidence=dataclasses.replace(ev, summary=text, trace=trace,
                                                                         reduction=summary)), ""
        if self._checked is None:
            self._checked = check_reduction(red)
        ok, why = self._checked
        if not ok:
            return None, f"the reduction did not pass its re-check: {why}"
        text = f"{ev.summary}; on the net reduced to {summary['places'][1]:,} places and " \
               f"{summary['transitions'][1]:,} transitions (every step re-checked on the original net)"
        steps = [s.to_json() for s in red.steps[:_MAX_STEPS_SHOWN]]
        return dataclasses.replace(ans, evidence=dataclasses.replace(ev, summary=text, reduction={
            **summary, "checked": True, "step_list": steps})), ""


def _initially(session: Session, bound: Bound) -> bool:
    """Depth 0 of every search: the target holds in the initial marking (the empty trace, replayed)."""
    from pnrd_formal.check.certificate import check_trace

    return bound.holds(session.net.initial) and check_trace(session.net, session.net.initial, (), bound)[0]


def check_property(session: Session, prop: Property, *, method: str = "auto", timeout: float = 10.0,
                   deadline: float | None = None) -> PropertyResult:
    """Answer one property (see module doc); UNKNOWN with the reason when nothing settles it."""
    t0 = time.perf_counter()
    deadline = t0 + timeout if deadline is None else min(deadline, t0 + timeout)
    if method not in METHODS:
        raise InputError(f"unknown method {method!r} (choose from {', '.join(METHODS)})")
    if prop.formula is None and prop.ctl is not None:
        from pnrd_formal.check import ctl

        if method not in ("auto", "explicit"):
            return PropertyResult(prop.id, Verdict.UNKNOWN, method, 0.0, NO_EVIDENCE,
                                  f"a CTL formula is decided on the explicit graph (--method auto or explicit), "
                                  f"not by {method}")
        return ctl.check(session, prop, deadline=deadline, fold_invariants=method == "auto")
    if prop.formula is None:
        return PropertyResult(prop.id, Verdict.UNKNOWN, "none", 0.0, NO_EVIDENCE, f"unsupported: {prop.unsupported}")
    if isinstance(prop.formula, UpperBound):
        from pnrd_formal.check.upper_bounds import upper_bound

        return upper_bound(session, prop, method=method, deadline=deadline)
    if not isinstance(prop.formula, Formula):
        return PropertyResult(prop.id, Verdict.UNKNOWN, "none", 0.0, NO_EVIDENCE,
                              f"unsupported: {type(prop.formula).__name__} is not a reachability property")
    bound = bind(prop.formula.target, session.net)
    if method in ("auto", "explicit") and _initially(session, bound):
        truth = prop.formula.verdict_if_reachable(True)
        return PropertyResult(prop.id, Verdict.TRUE if truth else Verdict.FALSE, "explicit",
                              time.perf_counter() - t0, Evidence("trace", "the initial marking satisfies the "
                                                                 "target (empty firing sequence)"), "")
    ans, reasons = session.reach(bound, method, deadline)
    if ans is not None:
        truth = prop.formula.verdict_if_reachable(ans.answer == Reach.REACHABLE)
        return PropertyResult(prop.id, Verdict.TRUE if truth else Verdict.FALSE, ans.method,
                              time.perf_counter() - t0, ans.evidence, "")
    return PropertyResult(prop.id, Verdict.UNKNOWN, method, time.perf_counter() - t0, NO_EVIDENCE, "; ".join(reasons))


def check_properties(net: PetriNet, properties: Iterable[Property], *, method: str = "auto", timeout: float = 10.0,
                     max_states: int | None = None, max_bytes: int | None = None, started: float | None = None,
                     total: float | None = None,
                     progress: Callable[[PropertyResult], None] | None = None) -> tuple[PropertyResult, ...]:
    """Answer every property of a file on ``net`` (each within ``timeout`` seconds), sharing one session.

    ``started`` (a perf_counter instant) is when the run began: property k (from 0) must end by
    ``started + (k + 1) * timeout`` as well as within its own ``timeout``. With ``total``, the
    whole run also ends by ``started + total``: each property gets the time left divided by the
    properties left (what an early one does not use goes to the later ones) -- ``check``'s
    ``--timeout`` is that total. By default the compiled kernels are loaded first and the run
    begins after that (the CLI does the same itself).
    """
    if started is None:
        methods.warm()  # the compiled kernels load (or compile, once per installation) before the clock starts
        started = time.perf_counter()
    session = Session(net, max_states=max_states, max_bytes=max_bytes)
    props = tuple(properties)
    out = []
    for k, prop in enumerate(props):
        deadline = started + (k + 1) * timeout
        if total is not None:
            now = time.perf_counter()
            deadline = min(deadline, now + max(0.0, started + total - now) / (len(props) - k))
        r = check_property(session, prop, method=method, timeout=timeout, deadline=deadline)
        out.append(r)
        if progress is not None:
            progress(r)
    return tuple(out)
