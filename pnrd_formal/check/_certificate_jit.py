"""Numba kernels of the fixpoint re-checks (imported only by :mod:`pnrd_formal.check.graph_certificate`).

Written apart from the fixpoint worklists (:mod:`pnrd_formal.check._graph_jit`): no queue, no
counter, only each state's local condition read off its successor list. Each checks the rows
``lo..hi`` (the caller walks the graph in pieces, its deadline looked at between them) and
returns the first state that breaks a condition and the number of the condition it breaks
(-1, 0 when none).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pnrd_formal import jit  # noqa: F401  (before the kernels: where numba caches them)


@njit(cache=True)
def ex_check(succ_ptr, succ, phi, z, lo, hi):
    """Z = E X φ: 1 when a state's membership differs from "some successor in φ"."""
    for s in range(lo, hi):
        any_in = False
        for e in range(succ_ptr[s], succ_ptr[s + 1]):
            if phi[succ[e]]:
                any_in = True
                break
        if any_in != z[s]:
            return s, 1
    return -1, 0


@njit(cache=True)
def eu_check(succ_ptr, succ, phi, psi, z, rank, lo, hi):
    """Z = E[φ U ψ] (see graph_certificate.check_eu): conditions 1..5."""
    for s in range(lo, hi):
        if psi[s] and not z[s]:
            return s, 1  # a ψ state outside
        if z[s] and not psi[s]:
            if not phi[s]:
                return s, 2  # a member with neither
            if rank[s] <= 0:
                return s, 3  # a member outside ψ without a positive rank
            down = False
            for e in range(succ_ptr[s], succ_ptr[s + 1]):
                t = succ[e]
                if z[t] and rank[t] < rank[s]:
                    down = True
                    break
            if not down:
                return s, 4  # no successor of smaller rank inside
        if not z[s] and phi[s]:
            for e in range(succ_ptr[s], succ_ptr[s + 1]):
                if z[succ[e]]:
                    return s, 5  # a φ state left out with a successor inside
    return -1, 0


@njit(cache=True)
def eg_check(succ_ptr, succ, phi, z, rank, ends, lo, hi):
    """Z = E G φ with paths ending in ``ends`` (see graph_certificate.check_eg): conditions 1..4."""
    for s in range(lo, hi):
        if z[s]:
            if not phi[s]:
                return s, 1  # a member outside φ
            if not ends[s]:
                into = False
                for e in range(succ_ptr[s], succ_ptr[s + 1]):
                    if z[succ[e]]:
                        into = True
                        break
                if not into:
                    return s, 2  # a member that neither ends nor goes on inside
        elif phi[s]:
            if ends[s] or rank[s] <= 0:
                return s, 3  # a φ state left out that ends or is unranked
            for e in range(succ_ptr[s], succ_ptr[s + 1]):
                t = succ[e]
                if z[t] or rank[t] >= rank[s]:
                    return s, 4  # a successor inside, or not ranked below it
    return -1, 0


def warm() -> None:
    """Compile (or load) the kernels on a two-state graph."""
    ptr = np.array([0, 1, 1], dtype=np.int64)
    succ = np.array([1], dtype=np.int32)
    a = np.array([True, False])
    r = np.array([0, 0], dtype=np.int32)  # the fixpoints' ranks (graph.Graph)
    ex_check(ptr, succ, a, a, 0, 2)
    eu_check(ptr, succ, a, a, a, r, 0, 2)
    eg_check(ptr, succ, a, a, r, a, 0, 2)
