"""The kernel's enabling rule compiled (numba), over the net's CSR arrays (:meth:`PetriNet.csr`).

The same rule as :func:`pnrd_formal.petri.firing.enabled_by` -- every input covered
(``m[i] >= w``), every inhibitor below its weight (``m[i] < w``) -- for the compiled engines
(the checker's explicit search and random walks), which index the arrays of ``net.csr()``:
transition ``j``'s inputs are ``pre_idx[pre_ptr[j]:pre_ptr[j + 1]]`` with weights ``pre_w``,
its inhibitors likewise. Imported only by those engines (numba is loaded there, not here).
"""

from __future__ import annotations

from numba import njit

from pnrd_formal import jit  # noqa: F401  (before the kernels: where numba caches them)


@njit(cache=True, inline="always")
def enabled(m, j, pre_ptr, pre_idx, pre_w, inh_ptr, inh_idx, inh_w):
    """Whether transition ``j`` is enabled in the unpacked marking ``m`` (inputs, then inhibitors)."""
    for a in range(pre_ptr[j], pre_ptr[j + 1]):
        if m[pre_idx[a]] < pre_w[a]:
            return False
    for a in range(inh_ptr[j], inh_ptr[j + 1]):
        if m[inh_idx[a]] >= inh_w[a]:
            return False
    return True


@njit(cache=True)
def enabled_all(m, pre_ptr, pre_idx, pre_w, inh_ptr, inh_idx, inh_w, out):
    """``out[j]`` = whether transition ``j`` is enabled in ``m``, for every transition."""
    for j in range(pre_ptr.shape[0] - 1):
        out[j] = enabled(m, j, pre_ptr, pre_idx, pre_w, inh_ptr, inh_idx, inh_w)


@njit(cache=True)
def enabled_list(m, pre_ptr, pre_idx, pre_w, inh_ptr, inh_idx, inh_w, piv_ptr, piv_tr, free_tr, out):
    """The transitions enabled in ``m``, written to ``out`` (in pivot order); how many. Only the transitions whose
    first input ``m`` marks (``piv_tr[piv_ptr[i]:piv_ptr[i + 1]]`` for place ``i``) and those without inputs
    (``free_tr``) are tried."""
    n = 0
    p = m.shape[0]
    for i0 in range(p + 1):
        if i0 < p:
            if m[i0] <= 0:
                continue
            lo, hi, arr = piv_ptr[i0], piv_ptr[i0 + 1], piv_tr
        else:
            lo, hi, arr = 0, free_tr.shape[0], free_tr
        for q in range(lo, hi):
            j = arr[q]
            if enabled(m, j, pre_ptr, pre_idx, pre_w, inh_ptr, inh_idx, inh_w):
                out[n] = j
                n += 1
    return n
