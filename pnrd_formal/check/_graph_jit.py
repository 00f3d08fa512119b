"""Numba kernels over a reachability graph in CSR form (imported only by :mod:`pnrd_formal.check.graph`).

The graph is ``succ[succ_ptr[s]:succ_ptr[s + 1]]``, the rows state ``s`` reaches by one
firing (one entry a firing: a state reached by two transitions is listed twice), as
:meth:`pnrd_formal.check.explicit.Explorer.successor_graph` rebuilds it. Each fixpoint returns
its set and a *rank* per state, the order in which the worklist decided it: the certificate
that :mod:`pnrd_formal.check.graph_certificate` re-checks state by state (a least fixpoint
is proved by ranks that decrease along the edges that justify membership).

The fixpoints are *resumable*: each kernel does a bounded piece -- a range of rows, or a
worklist until a budget of edges -- on arrays the caller allocated and keeps, and returns
where it stopped, so the caller looks at its deadline between two calls (a kernel call
cannot be interrupted). The work arrays are int32: rows are below 2**31.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from pnrd_formal import jit  # noqa: F401  (before the kernels: where numba caches them)


@njit(cache=True)
def count_targets(succ, lo, hi, pred_ptr):
    """The reverse index, pass 1 (edges ``lo..hi``): ``pred_ptr[t + 2]`` counts the edges into t."""
    for e in range(lo, hi):
        pred_ptr[succ[e] + 2] += 1


@njit(cache=True)
def place_sources(succ_ptr, succ, lo, hi, pred_ptr, pred):
    """The reverse index, pass 3 (rows ``lo..hi``), after pass 1's counts were summed in place: each edge s -> t is
    written at ``pred_ptr[t + 1]``, which moves on; once every row is placed ``pred_ptr[:n + 1]`` are the offsets."""
    for s in range(lo, hi):
        for e in range(succ_ptr[s], succ_ptr[s + 1]):
            t = succ[e] + 1
            pred[pred_ptr[t]] = s
            pred_ptr[t] += 1


@njit(cache=True)
def exists_next(phi, succ_ptr, succ, lo, hi, out):
    """E X φ on rows ``lo..hi``: some successor satisfies φ (a state without successors: false)."""
    for s in range(lo, hi):
        hit = False
        for e in range(succ_ptr[s], succ_ptr[s + 1]):
            if phi[succ[e]]:
                hit = True
                break
        out[s] = hit


@njit(cache=True)
def seed(goal, lo, hi, rank, queue, tail):
    """E[φ U ψ], start (rows ``lo..hi``): each goal state gets rank 0 and joins the queue; returns the new tail."""
    for s in range(lo, hi):
        if goal[s]:
            rank[s] = 0
            queue[tail] = s
            tail += 1
    return tail


@njit(cache=True)
def until_steps(phi, pred_ptr, pred, rank, queue, head, tail, budget):
    """E[φ U ψ] by a backward BFS from the ψ states through the φ states (rank = distance to ψ, -1 outside), until the
    queue is empty or about ``budget`` edges were walked; returns (head, tail)."""
    work = 0
    while head < tail and work < budget:
        t = queue[head]
        head += 1
        a, b = pred_ptr[t], pred_ptr[t + 1]
        work += b - a + 1
        for e in range(a, b):
            s = pred[e]
            if rank[s] < 0 and phi[s]:
                rank[s] = rank[t] + 1
                queue[tail] = s
                tail += 1
    return head, tail


@njit(cache=True)
def count_inside(inside, phi, succ_ptr, succ, lo, hi, cnt):
    """E G φ, start (rows ``lo..hi``): each candidate counts its edges into φ."""
    for s in range(lo, hi):
        if inside[s]:
            c = 0
            for e in range(succ_ptr[s], succ_ptr[s + 1]):
                if phi[succ[e]]:
                    c += 1
            cnt[s] = c


@njit(cache=True)
def seed_out(inside, cnt, dead, lo, hi, queue, tail):
    """E G φ, start (rows ``lo..hi``): a candidate that does not end and has no edge into φ leaves; returns the tail."""
    for s in range(lo, hi):
        if inside[s] and cnt[s] == 0 and not dead[s]:
            inside[s] = False
            queue[tail] = s
            tail += 1
    return tail


@njit(cache=True)
def globally_steps(inside, cnt, dead, pred_ptr, pred, rank, queue, head, tail, budget):
    """E G φ over maximal paths: the greatest Z ⊆ φ where each state is dead or has a successor in Z.

    Counting: a φ state keeps the number of its edges into the candidate set; one that is not
    dead and drops to 0 leaves, and its predecessors lose an edge. ``rank`` orders the states
    outside Z: 0 for ¬φ, then 1, 2, ... in the order they left (every successor of a state
    left before it). Runs until the queue is empty or about ``budget`` edges were walked;
    returns (head, tail).
    """
    work = 0
    while head < tail and work < budget:
        t = queue[head]
        head += 1
        rank[t] = head
        a, b = pred_ptr[t], pred_ptr[t + 1]
        work += b - a + 1
        for e in range(a, b):
            s = pred[e]
            if inside[s]:
                cnt[s] -= 1
                if cnt[s] == 0 and not dead[s]:
                    inside[s] = False
                    queue[tail] = s
                    tail += 1
    return head, tail


@njit(cache=True)
def path_steps(goal, allowed, succ_ptr, succ, par, queue, head, tail, budget):
    """A BFS from ``queue[0]`` for a ``goal`` state through ``allowed`` states (parents in ``par``, -1 unseen), until
    a goal is met, the queue is empty or about ``budget`` edges were walked; returns (head, tail, goal row or -1)."""
    work = 0
    while head < tail and work < budget:
        s = queue[head]
        head += 1
        if not allowed[s]:
            continue
        a, b = succ_ptr[s], succ_ptr[s + 1]
        work += b - a + 1
        for e in range(a, b):
            t = succ[e]
            if par[t] < 0:
                par[t] = s
                if goal[t]:
                    return head, tail, t
                queue[tail] = t
                tail += 1
    return head, tail, -1


@njit(cache=True)
def components(succ_ptr, succ, n):
    """Strongly connected components (iterative Tarjan): ``(component per state, how many)``.

    Tarjan's order: a component is numbered only after every component it reaches, so its
    edges lead to components of the same or a smaller number.
    """
    index = np.full(n, -1, dtype=np.int64)
    low = np.zeros(n, dtype=np.int64)
    comp = np.full(n, -1, dtype=np.int64)
    onstack = np.zeros(n, dtype=np.bool_)
    stack = np.empty(n, dtype=np.int64)
    call = np.empty(n, dtype=np.int64)  # the DFS: states whose edges are being walked
    edge = np.empty(n, dtype=np.int64)  # the next edge of each state on the call stack
    top = 0
    depth = 0
    counter = 0
    ncomp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        call[0] = root
        edge[0] = succ_ptr[root]
        depth = 1
        index[root] = low[root] = counter
        counter += 1
        stack[top] = root
        top += 1
        onstack[root] = True
        while depth > 0:
            s = call[depth - 1]
            e = edge[depth - 1]
            if e < succ_ptr[s + 1]:
                edge[depth - 1] = e + 1
                t = succ[e]
                if index[t] < 0:
                    index[t] = low[t] = counter
                    counter += 1
                    stack[top] = t
                    top += 1
                    onstack[t] = True
                    call[depth] = t
                    edge[depth] = succ_ptr[t]
                    depth += 1
                elif onstack[t] and index[t] < low[s]:
                    low[s] = index[t]
                continue
            depth -= 1
            if depth > 0:
                p = call[depth - 1]
                if low[s] < low[p]:
                    low[p] = low[s]
            if low[s] == index[s]:
                while True:
                    top -= 1
                    t = stack[top]
                    onstack[t] = False
                    comp[t] = ncomp
                    if t == s:
                        break
                ncomp += 1
    return comp, ncomp


@njit(cache=True)
def bottom(comp, ncomp, succ_ptr, succ, n):
    """Per component, whether no edge leaves it (a bottom component)."""
    out = np.ones(ncomp, dtype=np.bool_)
    for s in range(n):
        for e in range(succ_ptr[s], succ_ptr[s + 1]):
            if comp[succ[e]] != comp[s]:
                out[comp[s]] = False
                break
    return out
