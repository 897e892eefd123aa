"""numpy's and OpenBLAS's roundings, as kernels: a fused multiply-add, the 3-term
products and numpy's pairwise sum."""

from numba import types
from numba.extending import intrinsic
import numpy as np

from tactile_drake.sensor.kernels import kernel


@intrinsic
def fma(typingctx, x, y, z):
    """x * y + z rounded once (LLVM's fma: one instruction where the CPU has it)."""
    def codegen(context, builder, signature, args):
        return builder.fma(*args)
    return types.float64(types.float64, types.float64, types.float64), codegen


# The 3-term products numpy hands to OpenBLAS (this build: its Haswell kernels), as
# they round there (`0.0 +`: BLAS's y = 0 + (...), which turns a -0 into +0). R_SW is
# Drake's matrix, column-major.
@kernel
def gemm_entry(a0, a1, a2, b0, b1, b2):
    """An entry of (M, 3) @ R_SW.T for M >= 2 (dgemm: the terms fused in order)."""
    return 0.0 + fma(a2, b2, fma(a1, b1, a0 * b0))


@kernel
def gemv_entry(a0, a1, a2, b0, b1, b2):
    """An entry of r @ n_bar, r (M, 3) row-major, M >= 2 (dgemv's three-column tail)."""
    return 0.0 + fma(a2, b2, fma(a0, b0, a1 * b1))


@kernel
def plain_entry(a0, a1, a2, b0, b1, b2):
    """An entry of R_SW @ f (3,), of (1, 3) @ R_SW.T and of (1, 3) @ (3,): unfused."""
    return 0.0 + ((a0 * b0 + a1 * b1) + a2 * b2)


@kernel
def _pairwise_block(a, lo, n):
    """numpy's pairwise sum of a block of n <= 128 entries from a[lo], in a's dtype."""
    if n < 8:
        total = -np.zeros(1, a.dtype)[0]
        for i in range(lo, lo + n):
            total += a[i]
        return total
    r = a[lo:lo + 8].copy()
    i = 8
    while i < n - n % 8:
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for i in range(lo + i, lo + n):
        total += a[i]
    return total


@kernel
def pairwise_sum(a, nonzero):
    """numpy's pairwise summation of a contiguous float64 vector (ndarray.sum): blocks
    of up to 128 entries (8 accumulators), the halves of a longer range added.
    Iterative: numba's cache does not reload recursive functions safely. The entries
    from `nonzero` on must be +0 (or a.size): a range of them sums to +0 unread, and
    adding +0 changes no partial sum of non-negative terms."""
    # Post-order walk of the halving tree: tasks (kind, lo, n), kind 0 = sum the
    # range, 1 = add the two sums on top of the value stack.
    tasks = np.empty((128, 3), np.int64)
    values = np.empty(64, a.dtype)
    tasks[0, 0], tasks[0, 1], tasks[0, 2] = 0, 0, a.size
    n_tasks, n_values = 1, 0
    while n_tasks:
        n_tasks -= 1
        kind, lo, n = tasks[n_tasks, 0], tasks[n_tasks, 1], tasks[n_tasks, 2]
        if kind == 1:
            n_values -= 1
            values[n_values - 1] = values[n_values - 1] + values[n_values]
        elif lo >= nonzero:
            values[n_values] = 0.0
            n_values += 1
        elif n <= 128:
            values[n_values] = _pairwise_block(a, lo, n)
            n_values += 1
        else:
            half = n // 2
            half -= half % 8
            tasks[n_tasks, 0] = 1
            tasks[n_tasks + 1, 0], tasks[n_tasks + 1, 1] = 0, lo + half
            tasks[n_tasks + 1, 2] = n - half
            tasks[n_tasks + 2, 0], tasks[n_tasks + 2, 1], tasks[n_tasks + 2, 2] = 0, lo, half
            n_tasks += 3
    return values[0]
