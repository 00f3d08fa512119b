"""Witnesses from the state equation's integer solutions: a Parikh vector, realised by firing it.

Every firing sequence reaching m has a Parikh vector x (how often each transition fires) with
m = m0 + A·x. The converse does not hold, but often nearly: on the contest's Kanban or
SmallOperatingSystem a bound of thousands of tokens is reached by a sequence thousands of
firings long, which no search that scores one marking at a time gets to in seconds, while the
integer program ``m0 + A·x`` meets the target, x ≥ 0 integer, ``min Σx`` (HiGHS' MILP) gives
its counts at once. The counts are then *realised*: a transition still owed a firing and
enabled at the current marking (the kernel's rule, inhibitors included) fires, until none is
owed (the target is reached) or none owed is enabled (this order failed; a few seeded orders
are tried: first by transition order, then random). A realised sequence is replayed on the
kernel and the target evaluated there before it is reported (:func:`check_trace`).

ITS-tools' Parikh-guided walks are the model (Thierry-Mieg, "Structural reductions
revisited", 2020). Like the walks and the best-first search this method proves reachability
only: no realisation is UNKNOWN, never "unreachable".
"""

from __future__ import annotations

import random
import time
from typing import Any

import numpy as np

from pnrd_formal.check.formula import Bound
from pnrd_formal.check.linear import NotLinear, Row, dnf
from pnrd_formal.check.result import Evidence, Reach, ReachAnswer
from pnrd_formal.limits import CheckLimits
from pnrd_formal.petri.net import PetriNet

_NAME = "parikh"
#: linear systems of the target tried (each one MILP), and the orders tried per Parikh vector
_MAX_SYSTEMS, _ORDERS = 8, 4
#: firings a realisation may take (the Parikh vector's total; a larger one is not tried)
_MAX_FIRINGS = 2_000_000
#: firings between two looks at the clock
_CHECK_EVERY = 1024


def _milp(lp, rows: list[Row], deadline: float) -> tuple[str, np.ndarray | None]:
    """``min Σx`` s.t. m0 + A·x ≥ 0 meets ``rows``, x ≥ 0 integer: (status, integer x or None)."""
    from pnrd_formal.highs import highspy_module, quiet

    highspy = highspy_module()
    h = quiet(highspy)
    inf = highspy.kHighsInf
    P, T = lp.P, lp.T
    h.setOptionValue("time_limit", max(0.01, deadline - time.perf_counter()))
    # columns: x (T, integer); rows: m_i = m0_i + Σ_j A_ij x_j ≥ 0, then each target row over m as rows over x
    h.addCols(T, np.ones(T), np.zeros(T), np.full(T, inf), 0, np.zeros(T, dtype=np.int32),
              np.zeros(0, dtype=np.int32), np.zeros(0))
    h.changeColsIntegrality(T, np.arange(T, dtype=np.int32),
                            np.array([highspy.HighsVarType.kInteger] * T))
    # A as rows (place i: Σ_j A_ij x_j ≥ -m0_i)
    order = np.lexsort((lp.J, lp.I))
    ri, rj, rv = lp.I[order], lp.J[order], lp.D[order]
    r_starts = np.searchsorted(ri, np.arange(P)).astype(np.int32)
    h.addRows(P, -lp.m0, np.full(P, inf), len(ri), r_starts, rj.astype(np.int32), rv)
    for row in rows:  # Σ_i c_i m_i ≤ d  <=>  Σ_j (Σ_i c_i A_ij) x_j ≤ d − c·m0
        c = np.zeros(P)
        for i, v in row.coef:
            c[i] = float(v)
        g = np.bincount(lp.J, weights=c[lp.I] * lp.D, minlength=T) if len(lp.J) else np.zeros(T)
        nz = np.flatnonzero(g)
        h.addRows(1, np.array([-inf]), np.array([float(row.bound) - float(c @ lp.m0)]), len(nz),
                  np.zeros(1, dtype=np.int32), nz.astype(np.int32), g[nz])
    h.run()
    S = highspy.HighsModelStatus
    status = h.getModelStatus()
    if status in (S.kInfeasible, S.kUnboundedOrInfeasible):
        return "infeasible", None
    sol = h.getSolution()
    if status != S.kOptimal and not getattr(sol, "value_valid", False):
        return ("time" if status == S.kTimeLimit else h.modelStatusToString(status)), None
    x = np.rint(np.asarray(sol.col_value)).astype(np.int64)
    return "optimal" if status == S.kOptimal else "incumbent", np.maximum(x, 0)


def realise(net: PetriNet, counts: np.ndarray, *, deadline: float, seed: int = 0) -> list[int] | str:
    """Fire every transition as often as ``counts`` says, in some enabled order; the firing indices, or why not."""
    from pnrd_formal.check.best_first import net_arrays

    arrays = net_arrays(net)
    m = np.array(net.initial, dtype=np.int64)
    owed = counts.astype(np.int64).copy()
    total = int(owed.sum())
    rng = random.Random(seed)
    trace: list[int] = []
    for step in range(total):
        if step % _CHECK_EVERY == 0 and time.perf_counter() >= deadline:
            return f"time limit after {step:,} of {total:,} firings"
        en = arrays.enabled(m)
        cand = en[owed[en] > 0]
        if not cand.size:
            return f"stuck after {step:,} of {total:,} firings (no owed transition enabled)"
        j = int(cand.min()) if seed == 0 else int(cand[rng.randrange(cand.size)])
        idx, val = arrays.delta[j]
        m[idx] += val
        owed[j] -= 1
        trace.append(j)
    return trace


def prove(net: PetriNet, target: Bound, *, deadline: float, limits: CheckLimits | None = None,
          memo: dict[str, Any] | None = None) -> ReachAnswer:
    """The registry's interface (:mod:`pnrd_formal.check.methods`): a Parikh vector per linear system, realised."""
    from pnrd_formal.check.certificate import check_trace
    from pnrd_formal.check.state_equation import lp_model

    t0 = time.perf_counter()

    def unknown(reason: str) -> ReachAnswer:
        return ReachAnswer(Reach.UNKNOWN, _NAME, time.perf_counter() - t0, reason=reason)

    if target.holds(tuple(net.initial)):
        return ReachAnswer(Reach.REACHABLE, _NAME, 0.0, Evidence("trace", "the initial marking meets the target "
                                                                 "(empty firing sequence)", ()))
    try:
        systems = dnf(target)
    except NotLinear as exc:
        return unknown(f"the target is not linear: {exc}")
    lp = lp_model(memo, net)
    if lp.too_big or lp.exact_only:
        return unknown(lp.too_big or "numbers beyond 2^53 (no floating-point MILP)")
    limits = limits or CheckLimits()
    if lp.bytes_estimate(max((len(s) for s in systems), default=1)) * 4 > limits.max_bytes:
        return unknown("the integer program would not fit in the memory limit")
    why: list[str] = []
    for k, rows in enumerate(systems[:_MAX_SYSTEMS]):
        share = (deadline - time.perf_counter()) / (min(len(systems), _MAX_SYSTEMS) - k)
        until = time.perf_counter() + share
        status, x = _milp(lp, rows, time.perf_counter() + share * 0.5)
        if x is None:
            why.append(f"system {k + 1}: integer program {status}")
            continue
        if int(x.sum()) > _MAX_FIRINGS:
            why.append(f"system {k + 1}: Parikh vector of {int(x.sum()):,} firings (limit {_MAX_FIRINGS:,})")
            continue
        for seed in range(_ORDERS):
            got = realise(net, x, deadline=until, seed=seed)
            if isinstance(got, str):
                last = got
                if got.startswith("time"):
                    break
                continue
            trace = tuple(net.transitions[j] for j in got)
            ok, bad = check_trace(net, net.initial, trace, target)
            if ok:
                return ReachAnswer(Reach.REACHABLE, _NAME, time.perf_counter() - t0, Evidence(
                    "trace", f"firing sequence of {len(trace):,} step(s) realising an integer solution of the state "
                    f"equation (HiGHS MILP, {status}), replayed on the kernel", trace,
                    {"firings": len(trace), "order": seed}))
            last = f"replay rejected the realisation: {bad}"
        why.append(f"system {k + 1}: Parikh vector of {int(x.sum()):,} firing(s) not realised ({last})")
    if len(systems) > _MAX_SYSTEMS:
        why.append(f"{len(systems) - _MAX_SYSTEMS} more system(s) not tried")
    return unknown("; ".join(why) or "time limit")
