"""Compiled (numba) loops for the sensor's per-sample hot path.

One sample works on a few hundred contact samples and a few loaded windows, where
numpy's per-call cost (~2 µs) dominates. Each kernel performs the IEEE operations,
in the order, of the numpy code the signals were first made with (numpy's pairwise
sum; for the window moments this numpy build's einsum lanes; for the 3-term matrix
products the fused multiply-adds of its OpenBLAS, written out with rounding.fma), so on this
machine the signals are bit-identical to those. Another machine's numpy may order its
einsum lanes or BLAS products differently: tests/test_sensor_kernels.py therefore
checks the kernels against numpy references to within rounding, not bit for bit.
numba compiles without fastmath (no reassociation, no fused multiply-add but the
explicit ones). Transcendental
functions (tanh, expm1) stay in numpy: its SIMD versions need not round like libm's.

    contact     contact sampling and element loads (contact_sampling, element_loads)
    windows     the loaded windows: spots, moments (eqs. 5-9) and calibration (eq. 2)
    noise       numpy's PCG64, for the read noise of the windows alone
    rounding    numpy's and OpenBLAS's roundings the others share

cache=True keeps the machine code in __pycache__ beside these files (or numba's user
cache dir, or NUMBA_CACHE_DIR) after the first call, which compiles every kernel
once (README, sensor). Where none of those is writable the kernels compile anew in
each process, with a warning, rather than fail at import.
"""

import warnings

from numba import njit


def _probe():
    return 0


def _cache_available():
    """Whether numba finds somewhere to write this module's cache."""
    try:
        njit(cache=True)(_probe)
    except RuntimeError as error:  # "cannot cache function ...: no locator available"
        if "no locator" not in str(error):
            raise
        warnings.warn(f"{error}: the sensor kernels compile anew in each process (set "
                      "NUMBA_CACHE_DIR to a writable directory)", RuntimeWarning)
        return False
    return True


kernel = njit(cache=_cache_available())
