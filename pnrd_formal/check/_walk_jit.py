"""Numba kernel of the random-walk engine (imported only by :mod:`pnrd_formal.check.walk`)."""

from __future__ import annotations

import numpy as np
from numba import njit

from pnrd_formal import jit  # noqa: F401  (before the kernels: where numba caches them)

from pnrd_formal.petri._firing_jit import enabled_list

OK, OVERFLOW = 0, 1
INT64_MAX = np.iinfo(np.int64).max


@njit(cache=True)
def walk(m0, seed, rows, via, dead, pre_ptr, pre_idx, pre_w, d_ptr, d_idx, d_val, inh_ptr, inh_idx, inh_w,
         piv_ptr, piv_tr, free_tr):
    """Fire uniformly chosen enabled transitions from ``m0``; return (rows written, status).

    Row ``k`` of ``rows`` is the marking after ``k`` firings, ``via[k]`` the transition that
    led to it, ``dead[k]`` 1 when it enables nothing (the walk ends there). A marking tries
    only the transitions whose first input it marks (``piv_*``) and those without inputs
    (``free_tr``). An addition that could leave int64 ends the walk with OVERFLOW before it is
    made: no wrapped value is ever written.
    """
    np.random.seed(seed)
    p = m0.shape[0]
    cap = rows.shape[0]
    ntr = d_ptr.shape[0] - 1
    m = m0.copy()
    fireable = np.empty(ntr, dtype=np.int64)
    for i in range(p):
        rows[0, i] = m[i]
    k = 0
    while True:
        ne = enabled_list(m, pre_ptr, pre_idx, pre_w, inh_ptr, inh_idx, inh_w, piv_ptr, piv_tr, free_tr, fireable)
        dead[k] = 1 if ne == 0 else 0
        if ne == 0 or k + 1 >= cap:
            return k + 1, OK
        j = fireable[np.random.randint(ne)]
        for a in range(d_ptr[j], d_ptr[j + 1]):
            if d_val[a] > 0 and m[d_idx[a]] > INT64_MAX - d_val[a]:
                return k + 1, OVERFLOW
        for a in range(d_ptr[j], d_ptr[j + 1]):
            m[d_idx[a]] += d_val[a]
        k += 1
        for i in range(p):
            rows[k, i] = m[i]
        via[k] = j
