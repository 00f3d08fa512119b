"""UpperBounds (the MCC's ``place-bound``): the most tokens some places hold together, exact or an interval.

The bound of places P is the largest k such that ``tokens(P) >= k`` is reachable. It is
answered as two reachability questions with the evidence of each:

* **the value is reached**: a firing sequence to a marking with ``tokens(P) >= lo``, replayed on
  the kernel (the initial marking, the explicit search's best stored marking, an integer solution of the state
  equation fired in order (:mod:`pnrd_formal.check.parikh`), the best-first search, a random walk, BMC);
* **one more is unreachable**: ``tokens(P) >= hi + 1`` is proved unreachable by the state
  equation (``hi`` suggested by the LP maximum of ``Σ m[P]`` over m = m0 + A·x, and the proof a
  Farkas certificate re-checked exactly: P-invariant bounds are its special case), by a complete
  exploration, or by induction.

When ``lo == hi`` the answer is VALUE ``lo`` with both; otherwise UNKNOWN with the proven
interval ``[lo, hi]`` (``hi`` None when nothing bounds it). The search for a witness is
incremental: each witness found raises ``lo`` and the next question asks for one more token.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from pnrd_formal.check.certificate import check_farkas, check_trace
from pnrd_formal.check.formula import UpperBound, bind
from pnrd_formal.check.methods import get
from pnrd_formal.check.result import Evidence, PropertyResult, Reach, ReachAnswer, Verdict

# the session is the portfolio's (its net, limits, memo and run); typed loosely, as the portfolio imports this module
Session = Any

#: share of the time the LP maximum may use (the proof of hi + 1 then runs on what is left), and the shares of
#: what is left for the witnesses: the explicit search (its store grows across the properties of a net), an integer
#: solution of the state equation realised (for the proven bound), the best-first search (the proven bound when there
#: is one, else one more), walks, then BMC the rest
_LP_SHARE, _EXPLICIT_SHARE, _PARIKH_SHARE, _GUIDED_SHARE, _WALK_SHARE = 0.3, 0.6, 0.3, 0.4, 0.5


def _tokens(m, places: list[int]) -> int:
    return sum(int(m[i]) for i in places)


def _best_stored(session: Session, places: list[int], deadline: float, lo: int, hi: int | None):
    """Explore with the session's explicit search until the deadline, completion, or a stored marking holding ``hi``
    tokens in ``places``; return ((value, trace) of the best stored marking if it beats ``lo``, else None, complete).

    Rows are in BFS order and the first row of the largest value is taken: a shortest witness.
    """
    from pnrd_formal.check import explicit

    memo = session.memo
    ex = memo.get("explicit")
    if ex is None or ex.net is not session.net:
        ex = memo["explicit"] = explicit.Explorer(session.net, max_states=session.limits.max_states,
                                                  max_bytes=session.limits.max_bytes)
    best: tuple[int, int] | None = None  # (value, row)
    checked, bits = 0, ex.bits
    while True:
        if ex.bits != bits:  # restarted one width up: rows renumbered
            checked, bits, best = 0, ex.bits, None
        n = ex.count
        if n > checked:
            cols = ex.columns(checked, n)
            wide = ex.bits == 64
            total = cols.total(tuple(places))  # one pass over the packed rows when the store offers it
            if total is None:
                total = np.zeros(n - checked, dtype=object if wide else np.int64)
                for i in places:
                    total = total + (cols[i].astype(object) if wide else cols[i])
            row = int(np.argmax(total))
            if best is None or int(total[row]) > best[0]:
                best = (int(total[row]), checked + row)
            checked = n
        if hi is not None and best is not None and best[0] >= hi:
            break
        if not ex.step(deadline):
            if ex.count > checked:
                continue
            break
    if best is None or best[0] <= lo:
        return None, ex.complete
    return (best[0], ex.trace(best[1])), ex.complete


def upper_bound(session: Session, prop: Any, *, method: str, deadline: float) -> PropertyResult:
    """Answer one ``place-bound`` property (see module doc)."""
    from pnrd_formal.check import state_equation

    t0 = time.perf_counter()
    net = session.net
    spec: UpperBound = prop.formula
    zero = bind(spec.at_least(0), net)
    places = [zero.place[p] for p in zero.formula.left.places]  # the net's ids (display names resolved), repeats kept
    lo, trace = _tokens(net.initial, places), ()
    lo_how = "the initial marking"
    hi: int | None = None
    hi_cert: dict = {}
    hi_how = ""
    used: list[str] = []
    reasons: list[str] = []

    def witness(value: int, tr: tuple[str, ...], how: str) -> bool:
        nonlocal lo, trace, lo_how
        ok, why = check_trace(net, net.initial, tr, bind(spec.at_least(value), net))
        if not ok:
            reasons.append(f"{how}: witness rejected on replay: {why}")
            return False
        lo, trace, lo_how = value, tuple(tr), how
        return True

    def unreachable(k: int, share: float) -> ReachAnswer | None:
        """Prove ``tokens >= k`` unreachable with the proof methods; the answer or None."""
        target = bind(spec.at_least(k), net)
        names = ["state-equation", "induction"] if method == "auto" else [method]
        for name in names:
            if get(name).shows == "reachable":
                continue
            left = deadline - time.perf_counter()
            if left <= 0:
                return None
            ans = session.run(name, target, time.perf_counter() + left * share)
            if ans.answer == Reach.UNREACHABLE:
                return ans
            if ans.answer == Reach.UNKNOWN:
                reasons.append(f"{ans.method} (tokens >= {k}): {ans.reason}")
        return None

    # 1. the LP maximum suggests the bound; the state equation proves one more unreachable
    if method in ("auto", "state-equation"):
        st, value = state_equation.max_tokens(net, places, memo=session.memo,
                                              deadline=t0 + (deadline - t0) * _LP_SHARE)
        if st == "optimal" and value is not None and math.isfinite(value):
            guess = max(lo, math.floor(value + 1e-6))
            for k in (guess + 1, guess + 2):
                ans = unreachable(k, 0.5)
                if ans is not None:
                    hi, hi_cert, hi_how = k - 1, dict(ans.evidence.certificate), ans.method
                    used.append(ans.method)
                    break
        elif st == "unbounded":
            reasons.append("state equation: the LP is unbounded (no structural bound)")
        else:
            reasons.append(f"state equation LP: {st}")
    # 2. witnesses: the explicit search (its store, searched as a whole; complete: the exact bound)
    if (hi is None or lo < hi) and method in ("auto", "explicit"):
        share = _EXPLICIT_SHARE if method == "auto" else 1.0
        best, complete = _best_stored(session, places, time.perf_counter() + (deadline - time.perf_counter()) * share,
                                      lo, hi)
        if best is not None and witness(best[0], best[1], "explicit search"):
            used.append("explicit")
        if complete:
            ex = session.memo["explicit"]
            if hi is None or lo < hi:
                hi, hi_how = lo, "explicit"
                hi_cert = {"states": ex.count, "edges": ex.edges, "memory_bytes": ex.memory_bytes}
                used.append("explicit")
        else:
            reasons.append(f"explicit: {session.memo['explicit'].stopped or 'time limit'}")
    # 3. deeper witnesses: the best-first search straight for the proven bound (guided to it), walks one token more
    # at a time, then BMC straight for the proven bound
    plan = (("parikh", _PARIKH_SHARE), ("best-first", _GUIDED_SHARE), ("walk", _WALK_SHARE), ("bmc", 1.0)) \
        if method == "auto" else ((method, 1.0),) if method in ("parikh", "best-first", "walk", "bmc") else ()
    for name, share in plan:
        if name == "parikh" and hi is None:
            continue  # an integer solution for one more token at a time would be a walk's job
        until = time.perf_counter() + (deadline - time.perf_counter()) * share
        while (hi is None or lo < hi) and time.perf_counter() < until:
            want = hi if name in ("bmc", "best-first", "parikh") and hi is not None else lo + 1
            ans = session.run(name, bind(spec.at_least(want), net), until)
            if ans.answer != Reach.REACHABLE:
                reasons.append(f"{ans.method} (tokens >= {want}): {ans.reason}")
                break
            m = _final_marking(net, ans.evidence.trace)
            if not witness(_tokens(m, places), ans.evidence.trace, ans.method):
                break
            used.append(ans.method)
    secs = time.perf_counter() - t0
    if hi is not None and lo == hi:
        return _exact(prop, lo, trace, lo_how, hi_how, hi_cert, used, secs)
    why = "; ".join(reasons) or "time limit"
    return PropertyResult(prop.id, Verdict.UNKNOWN, method, secs, Evidence("bound", f"proven interval [{lo}, "
                          f"{'inf' if hi is None else hi}]: {lo} reached by {lo_how}", trace), why,
                          interval=(lo, hi))


def _final_marking(net, trace):
    from pnrd_formal.petri.firing import fire_sequence

    return fire_sequence(net, net.initial, trace)


def _exact(prop, value: int, trace, lo_how: str, hi_how: str, hi_cert: dict, used: list[str],
           secs: float) -> PropertyResult:
    kind = "exhaustive" if hi_how == "explicit" else "farkas" if hi_how.startswith("state-equation") else hi_how
    cert = {"value": value, "upper": {"method": hi_how, "kind": kind, "certificate": hi_cert}}
    method = ",".join(dict.fromkeys(used)) or "explicit"
    summary = (f"bound {value}: reached by {lo_how} ({len(trace)} firing(s), replayed on the kernel); "
               f"{value + 1} unreachable by {hi_how}")
    return PropertyResult(prop.id, Verdict.VALUE, method, secs, Evidence("bound", summary, trace, cert), "",
                          value=value)


def check_bound(net, spec: UpperBound, value: int, evidence: Evidence) -> tuple[bool, str]:
    """Re-check an exact bound's evidence apart: the trace reaches ``value`` tokens, and ``value + 1`` is unreachable
    by the certificate (a Farkas certificate re-checked exactly; an exhaustion is trusted to the explicit engine's
    own exactness, as for reachability)."""
    ok, why = check_trace(net, net.initial, evidence.trace, bind(spec.at_least(value), net))
    if not ok:
        return False, f"lower bound: {why}"
    upper = evidence.certificate.get("upper", {}) if isinstance(evidence.certificate, dict) else {}
    if evidence.certificate.get("value") != value:
        return False, "the certificate is for another value"
    if upper.get("kind") == "farkas":
        ok, why = check_farkas(net, net.initial, bind(spec.at_least(value + 1), net), upper.get("certificate", {}))
        return (ok, "" if ok else f"upper bound: {why}")
    if upper.get("kind") == "exhaustive":
        return True, ""
    return False, f"upper bound: no certificate this check reads ({upper.get('kind')!r})"
