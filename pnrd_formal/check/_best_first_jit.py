"""Numba kernels of the best-first search (imported only by :mod:`pnrd_formal.check.best_first`).

One call evaluates the relaxed-plan heuristic (FF's, over the net read as a delete-free task:
a place once marked stays marked, weights and inhibitors ignored) on a marking; the enabled
transitions come from the kernel's rule (:func:`pnrd_formal.petri._firing_jit.enabled_list`).
Every loop is linear in the net's arcs: a call takes tens of microseconds on a net of thousands
of transitions (70 us on depot pfile6's 438 places, 3,033 transitions, 31,986 arcs).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pnrd_formal import jit  # noqa: F401  (before the kernels: where numba caches them)


UNREACHED = np.iinfo(np.int64).max


@njit(cache=True)
def layers(m, pre_ptr, pre_idx, post_ptr, post_idx, cons_ptr, cons_tr, place_layer, tr_layer, support, count,
           queue):
    """Relaxed reachability from ``m`` in layers (h_max order): a place's layer, a transition's, each place's first
    achiever. ``count``/``queue`` are work arrays (transitions' unmet inputs, places in layer order)."""
    np_ = m.shape[0]
    nt = pre_ptr.shape[0] - 1
    head = tail = 0
    for p in range(np_):
        support[p] = -1
        if m[p] > 0:
            place_layer[p] = 0
            queue[tail] = p
            tail += 1
        else:
            place_layer[p] = UNREACHED
    for t in range(nt):
        count[t] = pre_ptr[t + 1] - pre_ptr[t]
        tr_layer[t] = UNREACHED
        if count[t] == 0:  # no input: applicable at layer 0
            tr_layer[t] = 0
            for a in range(post_ptr[t], post_ptr[t + 1]):
                q = post_idx[a]
                if place_layer[q] == UNREACHED:
                    place_layer[q] = 1
                    support[q] = t
                    queue[tail] = q
                    tail += 1
    while head < tail:
        p = queue[head]
        head += 1
        lp = place_layer[p]
        for a in range(cons_ptr[p], cons_ptr[p + 1]):
            t = cons_tr[a]
            count[t] -= 1
            if count[t] == 0:
                tr_layer[t] = lp
                for b in range(post_ptr[t], post_ptr[t + 1]):
                    q = post_idx[b]
                    if place_layer[q] == UNREACHED:
                        place_layer[q] = lp + 1
                        support[q] = t
                        queue[tail] = q
                        tail += 1


@njit(cache=True)
def _disjunct_plan(d, m, pre_ptr, pre_idx, tr_layer, support, chg_ptr, chg_tr, dis_ptr, row_ptr, co_idx, co_val,
                   row_bound, stamp, mark, stack):
    """The relaxed plan of disjunct ``d``: its size (-1: a violated row has no relaxed supporter); its transitions
    are those with ``mark[t] == stamp``."""
    size = 0
    top = 0
    for r in range(dis_ptr[d], dis_ptr[d + 1]):
        s = 0
        for a in range(row_ptr[r], row_ptr[r + 1]):
            s += co_val[a] * m[co_idx[a]]
        if s <= row_bound[r]:
            continue
        # the row's deficit counts beyond its first token: a relaxed plan moves any number of tokens at once, the
        # net one firing's worth a time (0 on a 1-safe net's rows, which are short by one token)
        top_coef = 1
        for a in range(row_ptr[r], row_ptr[r + 1]):
            top_coef = max(top_coef, abs(co_val[a]))
        size += (s - row_bound[r] + top_coef - 1) // top_coef - 1
        pick = -1
        for a in range(row_ptr[r], row_ptr[r + 1]):
            i = co_idx[a]
            # coefficient < 0: the row needs more tokens in i (producers), > 0: fewer (consumers)
            lo = chg_ptr[2 * i] if co_val[a] < 0 else chg_ptr[2 * i + 1]
            hi = chg_ptr[2 * i + 1] if co_val[a] < 0 else chg_ptr[2 * i + 2]
            for b in range(lo, hi):
                t = chg_tr[b]
                if tr_layer[t] != UNREACHED and (pick < 0 or tr_layer[t] < tr_layer[pick]):
                    pick = t
        if pick < 0:
            return -1
        if mark[pick] != stamp:
            mark[pick] = stamp
            size += 1
            stack[top] = pick
            top += 1
        while top > 0:  # the chosen transitions' unmarked inputs, by their first achievers
            top -= 1
            t = stack[top]
            for a in range(pre_ptr[t], pre_ptr[t + 1]):
                q = pre_idx[a]
                if m[q] > 0:
                    continue
                u = support[q]
                if mark[u] != stamp:
                    mark[u] = stamp
                    size += 1
                    stack[top] = u
                    top += 1
    return size


@njit(cache=True)
def relaxed_plan(m, pre_ptr, pre_idx, tr_layer, support, chg_ptr, chg_tr, dis_ptr, row_ptr, co_idx, co_val,
                 row_bound, stamp, mark, stack):
    """FF's relaxed-plan length to the target (a union of rows ``Σ c·m ≤ d``); -1 if no disjunct is relaxed-reachable.

    A violated row is supported by the earliest transition that moves one of its places the right way
    (``chg_*``: per place, its producers then its consumers, split at ``chg_ptr``'s odd entries); each chosen
    transition's unmarked inputs by their first achievers; a violated row's deficit beyond its first token (in
    firings' worth of its largest coefficient) is added. Returns (length, stamp): the best disjunct's plan is
    the transitions with ``mark[t] == stamp`` (stamps are fresh per disjunct, so ``mark`` is never cleared).
    """
    best = -1
    best_d = -1
    nd = dis_ptr.shape[0] - 1
    for d in range(nd):
        stamp += 1
        size = _disjunct_plan(d, m, pre_ptr, pre_idx, tr_layer, support, chg_ptr, chg_tr, dis_ptr, row_ptr, co_idx,
                              co_val, row_bound, stamp, mark, stack)
        if size >= 0 and (best < 0 or size < best):
            best, best_d = size, d
    if best_d >= 0 and best_d != nd - 1:  # mark the best disjunct's plan again, under the last stamp
        stamp += 1
        _disjunct_plan(best_d, m, pre_ptr, pre_idx, tr_layer, support, chg_ptr, chg_tr, dis_ptr, row_ptr, co_idx,
                       co_val, row_bound, stamp, mark, stack)
    return best, stamp


@njit(cache=True)
def heuristic(m, pre_ptr, pre_idx, post_ptr, post_idx, cons_ptr, cons_tr, chg_ptr, chg_tr, dis_ptr, row_ptr, co_idx,
              co_val, row_bound, place_layer, tr_layer, support, count, queue, stamp, mark, stack):
    """:func:`layers` then :func:`relaxed_plan` on ``m``: (the heuristic value or -1, the next stamp)."""
    layers(m, pre_ptr, pre_idx, post_ptr, post_idx, cons_ptr, cons_tr, place_layer, tr_layer, support, count, queue)
    return relaxed_plan(m, pre_ptr, pre_idx, tr_layer, support, chg_ptr, chg_tr, dis_ptr, row_ptr, co_idx, co_val,
                        row_bound, stamp, mark, stack)
