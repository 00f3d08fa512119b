"""Unreachability by the state equation refined with traps, on HiGHS, with a Farkas certificate checked exactly.

Every reachable marking satisfies m = m0 + A·x for the firing counts x ≥ 0 of a sequence
reaching it, and every trap marked at m0 stays marked (Esparza & Melzer's refinement). The
target is linearised into systems ``C·m ≤ d`` (:mod:`pnrd_formal.check.linear`). For each
system the rational relaxation is solved by HiGHS (an LP over x and m, sparse: nets of
thousands of places and transitions):

* **infeasible** -- by Farkas' lemma there are multipliers λ, μ ≥ 0 with z = λ·C − μ,
  z·A ≥ 0 and λ·d < z·m0. They are found by a second LP (the Farkas system itself, with
  λ·d − z·m0 ≤ −1 and the smallest total weight), *rationalised* (continued fractions of the
  solver's floats, scaled to integers) and re-checked in exact integers by
  :func:`pnrd_formal.check.certificate.check_system`. The floats are never trusted: only
  multipliers the exact check accepts count. When no rounding passes, Z3 (exact rationals)
  solves the Farkas system on the support the LP found, in a child process killed at the
  deadline; its answer is re-checked the same way. Z3 serves only there, where exactness needs it.
* **feasible** -- the places empty in the LP's solution may hold a trap marked at m0 (largest
  trap inside them, computed exactly): then ``Σ_trap m ≥ 1`` is added and the system is
  solved again; without such a trap the method says UNKNOWN -- a solution of the relaxation
  proves nothing.

Inhibitor arcs only remove firing sequences, so the relaxation, which ignores them, is an
over-approximation and stays sound (the target itself is encoded exactly, inhibitors
included). Unreachable only when every system is certified; reachability is never claimed.
The same LP bounds ``tokens(P)`` from above for UpperBounds (:func:`max_tokens`).
"""

from __future__ import annotations

import math
import time
from fractions import Fraction
from math import lcm
from typing import Any

import numpy as np

from pnrd_formal.check.certificate import check_farkas, check_system, deltas
from pnrd_formal.check.formula import Bound
from pnrd_formal.check.linear import NotLinear, Row, dnf
from pnrd_formal.check.result import Evidence, Reach, ReachAnswer
from pnrd_formal.limits import MAX_LP_SIZE, MAX_TRAPS, CheckLimits
from pnrd_formal.petri.net import PetriNet

#: a place whose LP value is at most this is "empty" for the trap refinement (the trap itself is checked exactly)
_EMPTY = 1e-7
#: denominators tried when rationalising the LP's multipliers, smallest first
_DENOMINATORS = (1, 2, 3, 4, 6, 8, 12, 24, 60, 120, 1000, 10**4, 10**6)
#: largest absolute arc weight or token count given to the floating-point LP (exactness is the re-check's job,
#: but past 2**53 the LP's own arithmetic is meaningless)
_FLOAT_EXACT = 2**53


def maximal_trap(net: PetriNet, places: set[int]) -> set[int]:
    """Return the largest trap inside ``places`` (possibly empty), by removing places that leak."""
    pre, post = net.pre_arcs, net.post_arcs
    q = set(places)
    changed = True
    while changed and q:
        changed = False
        for j in range(len(pre)):
            takes = [i for i, _ in pre[j] if i in q]
            if takes and not any(i in q for i, _ in post[j]):
                q.difference_update(takes)
                changed = True
    return q


class _Net:
    """The net's state equation as arrays (built once per net, kept in the caller's memo)."""

    def __init__(self, net: PetriNet) -> None:
        self.net = net
        self.P, self.T = len(net.places), len(net.transitions)
        d = deltas(net)
        counts = np.fromiter((len(x) for x in d), dtype=np.int64, count=self.T)
        self.J = np.repeat(np.arange(self.T, dtype=np.int64), counts)  # transition of each entry of A
        self.I = np.fromiter((i for x in d for i, _ in x), dtype=np.int64, count=int(counts.sum()))
        self.D = np.fromiter((float(c) for x in d for _, c in x), dtype=np.float64, count=int(counts.sum()))
        self.m0 = np.array([float(v) for v in net.initial], dtype=np.float64)
        self.delta = d
        self.too_big = ""
        size = self.P + self.T + len(self.I)
        if size > MAX_LP_SIZE:
            self.too_big = f"net too large for the LP state equation ({size:,} places + transitions + arcs, " \
                           f"limit {MAX_LP_SIZE:,})"
        #: weights or tokens past 2**53 mean nothing to a floating-point LP: Z3's exact rationals solve instead
        self.exact_only = bool((len(self.D) and float(np.abs(self.D).max()) > _FLOAT_EXACT)
                               or max((int(v) for v in net.initial), default=0) > _FLOAT_EXACT)

    def bytes_estimate(self, rows: int) -> int:
        """Bytes of the LP's arrays (a generous bound on HiGHS' own copy included)."""
        return 64 * (len(self.I) + self.P + self.T + rows * self.P)


def lp_model(memo: dict[str, Any] | None, net: PetriNet) -> _Net:
    """The net's state equation as arrays, kept in the caller's ``memo`` for the next question on the same net (the
    Parikh realisation's integer program reads the same arrays)."""
    if memo is None:
        return _Net(net)
    got = memo.get("state-equation")
    if got is None or got.net is not net:
        got = memo["state-equation"] = _Net(net)
    return got


def _status(h, highspy) -> str:
    s = h.getModelStatus()
    S = highspy.HighsModelStatus
    if s == S.kOptimal:
        return "optimal"
    if s in (S.kInfeasible, S.kUnboundedOrInfeasible):
        return "infeasible"
    if s == S.kUnbounded:
        return "unbounded"
    if s == S.kTimeLimit:
        return "time"
    return f"HiGHS status {h.modelStatusToString(s)}"


def _primal(lp: _Net, rows: list[Row], deadline: float, objective: dict[int, float] | None = None):
    """Solve m = m0 + A·x, x ≥ 0, m ≥ 0, rows; return (status, m values or None, objective value).

    Columns are x (T of them) then m (P); the P equality rows are ``m_i − Σ_j A_ij x_j = m0_i``.
    With ``objective`` (place: weight), maximise it instead of finding any solution.
    """
    from pnrd_formal.highs import highspy_module as load_highspy, quiet as quiet_highs

    highspy = load_highspy()
    h = quiet_highs(highspy)
    inf = highspy.kHighsInf
    P, T = lp.P, lp.T
    h.setOptionValue("time_limit", max(0.01, deadline - time.perf_counter()))
    h.addRows(P, lp.m0, lp.m0, 0, np.zeros(P, dtype=np.int32), np.zeros(0, dtype=np.int32), np.zeros(0))
    # x columns: -A entries, column-wise (entries of A are stored per transition, so already grouped)
    starts = np.searchsorted(lp.J, np.arange(T)).astype(np.int32)
    h.addCols(T, np.zeros(T), np.zeros(T), np.full(T, inf), len(lp.I), starts, lp.I.astype(np.int32), -lp.D)
    cost = np.zeros(P)
    if objective:
        for i, w in objective.items():
            cost[i] = -w  # HiGHS minimises
    h.addCols(P, cost, np.zeros(P), np.full(P, inf), P, np.arange(P, dtype=np.int32),
              np.arange(P, dtype=np.int32), np.ones(P))
    if rows:
        r_starts, r_idx, r_val = [], [], []
        for row in rows:
            r_starts.append(len(r_idx))
            r_idx.extend(T + i for i, _ in row.coef)
            r_val.extend(float(c) for _, c in row.coef)
        h.addRows(len(rows), np.full(len(rows), -inf), np.array([float(r.bound) for r in rows]), len(r_idx),
                  np.array(r_starts, dtype=np.int32), np.array(r_idx, dtype=np.int32), np.array(r_val))
    h.run()
    st = _status(h, highspy)
    if st != "optimal":
        return st, None, None
    sol = np.asarray(h.getSolution().col_value)
    return st, sol[T:], -h.getInfo().objective_function_value if objective else 0.0


def _z3_primal(net: PetriNet, rows: list[Row], timeout: float) -> tuple[str, list[Fraction] | None]:
    """The relaxation in Z3's exact rationals (for nets whose numbers a float LP cannot hold): (status, m or None)."""
    from pnrd_formal.check.smt import answer, load_z3

    z3 = load_z3()
    s = z3.SolverFor("QF_LRA")
    s.set("timeout", max(1, int(timeout * 1000)))
    delta = deltas(net)
    x = [z3.Real(f"x{j}") for j in range(len(delta))]
    terms: list[list[Any]] = [[] for _ in net.places]
    for j, d in enumerate(delta):
        for i, c in d:
            terms[i].append(c * x[j])
    m = []
    for i in range(len(net.places)):
        mi = z3.RealVal(int(net.initial[i])) + z3.Sum(terms[i]) if terms[i] else z3.RealVal(int(net.initial[i]))
        m.append(mi)
        if terms[i]:
            s.add(mi >= 0)
    for v in x:
        s.add(v >= 0)
    for row in rows:
        s.add(z3.Sum([c * m[i] for i, c in row.coef] or [z3.RealVal(0)]) <= row.bound)
    res = answer(z3, s.check())
    if res == "unsat":
        return "infeasible", None
    if res != "sat":
        return "Z3 gave up on the relaxation", None
    model = s.model()
    out = []
    for mi in m:
        v = model.eval(mi, model_completion=True)
        out.append(Fraction(v.numerator_as_long(), v.denominator_as_long()) if z3.is_rational_value(v)
                   else Fraction(1))  # not a number: never "empty", so no trap is built on it
    return "optimal", out


def _farkas_lp(lp: _Net, rows: list[Row], deadline: float) -> tuple[str, np.ndarray | None]:
    """Solve the Farkas system λ, μ ≥ 0, z = λ·C − μ, z·Δ_j ≥ 0 for all j, λ·d − z·m0 ≤ −1 (least total weight)."""
    from pnrd_formal.highs import highspy_module as load_highspy, quiet as quiet_highs

    highspy = load_highspy()
    h = quiet_highs(highspy)
    inf = highspy.kHighsInf
    P, T, R = lp.P, lp.T, len(rows)
    h.setOptionValue("time_limit", max(0.01, deadline - time.perf_counter()))
    n = R + P
    h.addVars(n, np.zeros(n), np.full(n, inf))
    h.changeColsCost(n, np.arange(n, dtype=np.int32), np.ones(n))
    # row j (one per transition): Σ_r λ_r (c_r·Δ_j) − Σ_i μ_i Δ_ij ≥ 0; then the normalisation row
    ent_rows = [lp.J]
    ent_cols = [R + lp.I]
    ent_vals = [-lp.D]
    norm = np.zeros(n)
    for r, row in enumerate(rows):
        c = np.zeros(P)
        for i, v in row.coef:
            c[i] = float(v)
        g = np.bincount(lp.J, weights=c[lp.I] * lp.D, minlength=T) if len(lp.J) else np.zeros(T)
        nz = np.flatnonzero(g)
        ent_rows.append(nz)
        ent_cols.append(np.full(len(nz), r, dtype=np.int64))
        ent_vals.append(g[nz])
        norm[r] = float(row.bound) - float(c @ lp.m0)  # λ·d − λ·C·m0
    norm[R:] = lp.m0  # + μ·m0
    rr, cc, vv = np.concatenate(ent_rows), np.concatenate(ent_cols), np.concatenate(ent_vals)
    order = np.lexsort((cc, rr))
    rr, cc, vv = rr[order], cc[order], vv[order]
    starts = np.searchsorted(rr, np.arange(T)).astype(np.int32)
    h.addRows(T, np.zeros(T), np.full(T, inf), len(rr), starts, cc.astype(np.int32), vv)
    nzn = np.flatnonzero(norm)
    h.addRows(1, np.array([-inf]), np.array([-1.0]), len(nzn), np.zeros(1, dtype=np.int32), nzn.astype(np.int32),
              norm[nzn])
    h.run()
    st = _status(h, highspy)
    if st != "optimal":
        return st, None
    return st, np.asarray(h.getSolution().col_value)


def integer_scaling(values: np.ndarray, support, den: int) -> dict[int, int]:
    """The floats ``values[support]`` as fractions of denominator at most ``den`` (continued fractions), scaled by the
    least common multiple of their denominators to integers: index -> integer (candidates for an exact check)."""
    fr = {int(k): Fraction(float(values[k])).limit_denominator(den) for k in support}
    common = lcm(*(f.denominator for f in fr.values())) if fr else 1
    return {k: int(f * common) for k, f in fr.items()}


def _rationalise(net: PetriNet, m0, rows: list[Row], values: np.ndarray, delta) -> tuple[list[int], list[int]] | None:
    """Integer multipliers from the LP's floats that pass the exact check, or None."""
    R = len(rows)
    vals = np.where(values > 1e-12, values, 0.0)
    top = float(vals.max()) if len(vals) else 0.0
    if top <= 0 or not math.isfinite(top):
        return None
    support = np.flatnonzero(vals)
    for scale_by in (1.0, float(vals[support].min())):
        scaled = vals / scale_by
        for den in _DENOMINATORS:
            ints = [0] * len(vals)
            for k, v in integer_scaling(scaled, support, den).items():
                ints[k] = max(0, v)
            lam, mu = ints[:R], ints[R:]
            if check_system(net, m0, rows, lam, mu, delta)[0]:
                return lam, mu
    return None


def _z3_farkas(net: PetriNet, m0, rows: list[Row], support: list[int] | None, timeout: float):
    """The Farkas system in Z3's exact rationals, on ``support`` (variables outside it fixed to 0); integers or None."""
    from pnrd_formal.check.smt import answer, load_z3

    z3 = load_z3()
    s = z3.SolverFor("QF_LRA")
    s.set("timeout", max(1, int(timeout * 1000)))
    P, R = len(net.places), len(rows)
    keep = set(range(R + P)) if support is None else set(support)
    var = {k: z3.Real(f"v{k}") for k in keep}
    zt: list[list[Any]] = [[] for _ in range(P)]
    for i in range(P):
        if R + i in var:
            zt[i].append(-var[R + i])
    for r, row in enumerate(rows):
        if r in var:
            for i, c in row.coef:
                zt[i].append(c * var[r])
    z = [z3.Sum(t) if t else z3.RealVal(0) for t in zt]
    for v in var.values():
        s.add(v >= 0)
    for d in deltas(net):
        terms = [c * z[i] for i, c in d if zt[i]]
        if terms:
            s.add(z3.Sum(terms) >= 0)
    s.add(z3.Sum([row.bound * var[r] for r, row in enumerate(rows) if r in var] or [z3.RealVal(0)])
          - z3.Sum([int(m0[i]) * z[i] for i in range(P) if m0[i] and zt[i]] or [z3.RealVal(0)]) <= -1)
    if answer(z3, s.check()) != "sat":
        return None
    model = s.model()

    def frac(k: int) -> Fraction:
        if k not in var:
            return Fraction(0)
        w = model.eval(var[k], model_completion=True)
        return Fraction(w.numerator_as_long(), w.denominator_as_long())

    fr = [frac(k) for k in range(R + P)]
    scale = lcm(*(f.denominator for f in fr)) if fr else 1
    ints = [int(f * scale) for f in fr]
    return ints[:R], ints[R:]


def _certify(net: PetriNet, lp: _Net, rows: list[Row], deadline: float) -> tuple[list[int], list[int]] | str:
    """Exact Farkas multipliers for an infeasible system, or the reason there are none in time."""
    m0 = net.initial
    st, values = ("exact only", None) if lp.exact_only else _farkas_lp(lp, rows, deadline)
    support = None
    if st == "optimal":
        got = _rationalise(net, m0, rows, values, lp.delta)
        if got is not None:
            return got
        support = [int(k) for k in np.flatnonzero(values > 1e-9)]
    elif st == "time":
        return "time limit in the Farkas LP"
    from pnrd_formal import child

    for sup in ([support] if support is not None else []) + [None]:
        left = deadline - time.perf_counter()
        if left <= 0:
            return "time limit before the exact Farkas system was solved"
        try:
            got = child.run(_z3_farkas, net, m0, rows, sup, left, deadline=deadline)
        except child.ChildFailed as exc:
            return f"exact Farkas system (Z3): {exc}"
        if got is not None and check_system(net, m0, rows, got[0], got[1], lp.delta)[0]:
            return got
    return "relaxation infeasible in floating point, but no exact Farkas certificate found"


def _inequality(net: PetriNet, m0, rows: list[Row], lam: list[int], mu: list[int]) -> str:
    """The certificate in words: z·m never falls below z·m0, while the target needs z·m ≤ λ·d."""
    z = [-v for v in mu]
    for lr, row in zip(lam, rows):
        for i, c in row.coef:
            z[i] += lr * c
    coef = {1: "", -1: "-"}
    terms = " + ".join(f"{coef.get(v, f'{v}*')}{net.places[i]}" for i, v in enumerate(z) if v)
    terms = terms.replace("+ -", "- ") or "0"
    if len(terms) > 2000:
        terms = terms[:2000] + " ..."
    low = sum(v * int(m0[i]) for i, v in enumerate(z))
    high = sum(lr * row.bound for lr, row in zip(lam, rows))
    return f"{terms} >= {low} on every reachable marking (never decreases); the target needs it <= {high}"


def prove(net: PetriNet, target: Bound, *, deadline: float, limits: CheckLimits | None = None,
          memo: dict[str, Any] | None = None, max_traps: int = MAX_TRAPS) -> ReachAnswer:
    """Try to prove the target unreachable (see module doc); never answers reachable."""
    t0 = time.perf_counter()
    limits = limits or CheckLimits()

    def unknown(reason: str, name: str = "state-equation") -> ReachAnswer:
        return ReachAnswer(Reach.UNKNOWN, name, time.perf_counter() - t0, reason=reason)

    try:
        systems = dnf(target)
    except NotLinear as exc:
        return unknown(str(exc))
    lp = lp_model(memo, net)
    if lp.too_big:
        return unknown(lp.too_big)
    need = lp.bytes_estimate(max(len(s) for s in systems) + max_traps if systems else 1)
    if need > limits.max_bytes:
        return unknown(f"the LP would need about {need:,} bytes (limit {limits.max_bytes:,})")
    m0 = net.initial
    traps: list[set[int]] = []
    trap_rows: list[Row] = []
    proofs: list[dict[str, Any]] = [{} for _ in systems]
    pending = list(range(len(systems)))
    while pending:
        k = pending[0]
        rows = systems[k] + trap_rows
        if time.perf_counter() >= deadline:
            return unknown(f"time limit with {len(pending)} of {len(systems)} linear systems open")
        if lp.exact_only:
            from pnrd_formal import child

            try:
                status, sol = child.run(_z3_primal, net, rows, deadline - time.perf_counter(), deadline=deadline)
            except child.ChildFailed as exc:
                return unknown(f"exact relaxation (Z3): {exc}")
        else:
            status, sol, _ = _primal(lp, rows, deadline)
        if status == "time":
            return unknown(f"time limit in the LP with {len(pending)} of {len(systems)} linear systems open")
        if status == "infeasible":
            got = _certify(net, lp, rows, deadline)
            if isinstance(got, str):
                return unknown(got)
            proofs[k] = {"lambda": got[0], "mu": got[1], "inequality": _inequality(net, m0, rows, got[0], got[1])}
            pending.pop(0)
            continue
        if status != "optimal":
            return unknown(f"the LP ended with {status}")
        empty = {i for i, v in enumerate(sol) if v <= _EMPTY}
        q = maximal_trap(net, empty)
        if not q or sum(int(m0[i]) for i in q) < 1 or len(traps) >= max_traps:
            return unknown(f"state equation feasible (with {len(traps)} trap(s)); proves nothing")
        traps.append(q)
        trap_rows.append(Row(tuple((i, -1) for i in sorted(q)), -1))
        # a new trap row applies to every system: earlier proofs are kept with a 0 multiplier for it
        for done in range(len(systems)):
            if proofs[done]:
                proofs[done]["lambda"].append(0)
    cert = {"traps": [[net.places[i] for i in sorted(q)] for q in traps], "systems": proofs}
    ok, why = check_farkas(net, m0, target, cert)
    secs = time.perf_counter() - t0
    method = "state-equation+traps" if traps else "state-equation"
    if not ok:  # the exact re-check of the whole certificate is the authority
        return unknown(f"certificate rejected by the exact re-check: {why}", method)
    return ReachAnswer(Reach.UNREACHABLE, method, secs,
                       Evidence("farkas", f"state equation infeasible for {len(systems)} linear system(s)"
                                f"{f' with {len(traps)} trap(s)' if traps else ''} (HiGHS); Farkas multipliers "
                                "re-checked in exact integers", certificate=cert))


def max_tokens(net: PetriNet, places: list[int], *, deadline: float, memo: dict[str, Any] | None = None,
               traps: list[set[int]] = ()) -> tuple[str, float | None]:
    """Maximise ``Σ m[places]`` over the state equation: ("optimal", value), ("unbounded", None) or (reason, None).

    A float, a hint only: the bound it suggests is proved by :func:`prove` on ``tokens ≥ k + 1``.
    """
    lp = lp_model(memo, net)
    if lp.too_big or lp.exact_only:
        return lp.too_big or "numbers beyond 2^53 (no floating-point LP)", None
    weights: dict[int, float] = {}
    for i in places:
        weights[i] = weights.get(i, 0.0) + 1.0
    rows = [Row(tuple((i, -1) for i in sorted(q)), -1) for q in traps]
    st, _sol, value = _primal(lp, rows, deadline, objective=weights)
    if st == "optimal":
        return st, value
    if st == "infeasible" and not traps:  # x = 0 is a solution: HiGHS' "unbounded or infeasible" is unbounded
        return "unbounded", None
    return st, None
