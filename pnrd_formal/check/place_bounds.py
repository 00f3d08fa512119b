"""Place bounds from sub-invariants: one LP model for every place, each bound re-checked in exact integers.

A *sub-invariant* is a weight vector y ≥ 0 over the places with y·Δ_t ≤ 0 for every transition t
(Δ_t = post − pre): no firing increases y·m, so every reachable marking has y·m ≤ y·m0, and a
place p with y_p > 0 holds at most ⌊y·m0 / y_p⌋ tokens. P-semiflows (y·Δ_t = 0) are the special
case; the inequality admits more nets (places that leak tokens). Inhibitor arcs only forbid
firings: the argument holds with them.

For OneSafe and the deadlock relaxation of safe nets (:mod:`pnrd_formal.check.global_properties`)
every place must be bounded by k (k = 1). One HiGHS model (variables y, one row per
transition) serves every place: for a place p not yet covered, y_p ≥ 1 is set and y·m0
minimised (warm-started from the last solution); below k + 1 the solution is rationalised
(denominators tried smallest first) and re-checked exactly -- y ≥ 0 integers, y·Δ_t ≤ 0 for
every t -- and then covers every place q with y·m0 < (k + 1)·y_q, not p alone. The floats are
never trusted: only a vector the exact check accepts covers anything. It is the dual of the
state equation's ``max m(p)`` (:func:`pnrd_formal.check.state_equation.max_tokens`), without
one model a place.
"""

from __future__ import annotations

import time

import numpy as np

from pnrd_formal.check.certificate import deltas
from pnrd_formal.check.state_equation import integer_scaling
from pnrd_formal.petri.net import PetriNet

#: denominators tried when rationalising an LP solution, smallest first
_DENOMINATORS = (1, 2, 3, 4, 6, 8, 12, 24, 60, 120, 1000)
#: an LP optimum this far below k + 1 is worth rationalising
_MARGIN = 1e-6


def check_cover(net: PetriNet, cover: list[dict[str, int]], k: int, places: list[str] | None = None
                ) -> tuple[bool, str]:
    """Re-check a cover exactly: each y ≥ 0 integer with y·Δ_t ≤ 0 for every t, and every place of ``places``
    (default: all) has some y with y·m0 < (k + 1)·y_p. Returns ``(ok, first fault)``."""
    covered: set[int] = set()
    delta = deltas(net)
    for n, y in enumerate(cover):
        if not isinstance(y, dict):
            return False, f"vector {n} is not a mapping of places to weights"
        try:
            vec = {net.place_index(p): c for p, c in y.items()}
        except Exception as exc:  # noqa: BLE001 - an unknown place: the certificate is not about this net
            return False, f"vector {n}: {exc}"
        if any(type(c) is not int or c < 0 for c in vec.values()):
            return False, f"vector {n}: a weight is not a non-negative integer"
        for j, d in enumerate(delta):
            if sum(vec.get(i, 0) * c for i, c in d) > 0:
                return False, f"vector {n}: y·Δ > 0 for transition {net.transitions[j]} (a firing increases y·m)"
        total = sum(c * int(net.initial[i]) for i, c in vec.items())
        covered |= {i for i, c in vec.items() if c and total < (k + 1) * c}
    want = range(len(net.places)) if places is None else [net.place_index(p) for p in places]
    missing = [net.places[i] for i in want if i not in covered]
    if missing:
        return False, f"place {missing[0]} is not bounded by {k}"
    return True, ""


def _integers(net: PetriNet, values: np.ndarray, delta, k: int, p: int) -> dict[int, int] | None:
    """Integer weights from the LP's floats that pass the exact test for place ``p``, or None."""
    vals = np.where(values > 1e-9, values, 0.0)
    support = np.flatnonzero(vals)
    for den in _DENOMINATORS:
        y = {i: v for i, v in integer_scaling(vals, support, den).items() if v > 0}
        if not y.get(p):
            continue
        if any(sum(y.get(i, 0) * c for i, c in d) > 0 for d in delta):
            continue
        if sum(c * int(net.initial[i]) for i, c in y.items()) < (k + 1) * y[p]:
            return y
    return None


def bound_cover(net: PetriNet, k: int, *, deadline: float, places: list[str] | None = None
                ) -> tuple[list[dict[str, int]] | None, str]:
    """Sub-invariants bounding every place of ``places`` (default: all) by ``k`` (see module doc).

    Returns ``(cover, "")`` -- the vectors as {place: weight}, each tested exactly -- or ``(None, why)``
    naming the first place left open (LP optimum too high, or the time limit).
    """
    from pnrd_formal.highs import highspy_module, quiet

    delta = deltas(net)
    P, T = len(net.places), len(net.transitions)
    if max((abs(c) for d in delta for _, c in d), default=0) > 2**53 or max(net.initial, default=0) > 2**53:
        return None, "weights or tokens beyond 2^53 (no floating-point LP)"
    want = list(range(P)) if places is None else [net.place_index(p) for p in places]
    if not want:
        return [], ""
    highspy = highspy_module()
    h = quiet(highspy)
    inf = highspy.kHighsInf
    m0 = np.array([float(v) for v in net.initial])
    h.addVars(P, np.zeros(P), np.full(P, inf))
    h.changeColsCost(P, np.arange(P, dtype=np.int32), m0)
    starts, idx, val = [], [], []
    for d in delta:
        starts.append(len(idx))
        for i, c in d:
            idx.append(i)
            val.append(float(c))
    if T:
        h.addRows(T, np.full(T, -inf), np.zeros(T), len(idx), np.array(starts, dtype=np.int32),
                  np.array(idx, dtype=np.int32), np.array(val))
    covered: set[int] = set()
    cover: list[dict[str, int]] = []
    for p in want:
        if p in covered:
            continue
        left = deadline - time.perf_counter()
        if left <= 0:
            return None, f"time limit with {sum(1 for q in want if q not in covered):,} place(s) not bounded yet"
        h.setOptionValue("time_limit", max(0.01, left))
        h.changeColBounds(p, 1.0, inf)
        h.run()
        status = h.getModelStatus()
        ok = status == highspy.HighsModelStatus.kOptimal
        value = h.getInfo().objective_function_value if ok else None
        sol = np.asarray(h.getSolution().col_value) if ok else None
        h.changeColBounds(p, 0.0, inf)
        if not ok:
            return None, f"place {net.places[p]}: no sub-invariant weighs it (LP {h.modelStatusToString(status)})"
        if value >= k + 1 - _MARGIN:
            return None, f"place {net.places[p]}: the best sub-invariant bounds it by {value:.6g} (not {k})"
        y = _integers(net, sol, delta, k, p)
        if y is None:
            return None, f"place {net.places[p]}: no rounding of the LP's sub-invariant passes the exact check"
        total = sum(c * int(net.initial[i]) for i, c in y.items())
        covered |= {i for i, c in y.items() if total < (k + 1) * c}
        cover.append({net.places[i]: c for i, c in sorted(y.items())})
    return cover, ""  # each vector passed the exact test as it was found; the caller re-checks the whole (check_cover)

