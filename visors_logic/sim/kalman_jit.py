"""The GNC's compiled kernels (numba, optional: the ``fast`` extra): the navigation filter's
measurement update, its time update, a skip's measurement-only slots, GNC-046's clearance.

Why: a pair-day run makes ~1,200 measurement updates of two 6-state filters (gnc.Navigation,
one a minute each), and in numpy every 6x6 product, sum and inverse is a call costing more than
its arithmetic: ~25 calls per filter and update, about a third of a pair-day's CPU time, the
rest being spread thin over the engine (issue #11: 1,000 pair-days in <= 120 s on two cores).
One compiled call per filter does the same update. Without numba (or with the environment
variable VISORS_LOGIC_NO_JIT=1) gnc._kalman_update runs its numpy form: the same algebra, the
same results to rounding (tests/sim/test_navigation.py compares both on the same inputs), the
same random draws; a campaign's discrete outcomes do not depend on which ran.

The kernel (its source in _kalman_kernel.py, imported only with numba; ``cache=True``: compiled
once per machine into this package's __pycache__, loaded by the first kernel() call), from
the filter's model and the measurement epoch's model (RelativeOrbitModel.kernel_params): time
update x <- Phi x + rate d, P <- Phi P Phi^T + Q dt (if dt > 0; Phi and d from roe's
stm1_entries and drag1_entries compiled from their Python source: one definition); the
measurement map M diag(sd), R = M diag(sd)^2 M^T (roe.rtn_to_roe_entries, likewise: the per-slot
set-up that cost as much as the update in Python, issue #11); S = P + R factored by
Cholesky (S is positive definite: R is); K = P S^-1 by two triangular solves; x <- x + K (z - x)
with z = truth + M_sd v; P <- K R (H = I: the Joseph form's value, see gnc._kalman_update); and
the squared Frobenius norm of P's RN block (gnc.Navigation.sigma_exceeds).

Two more kernels from the same source: the time update alone (predictor(): Navigation.predict
between measurements), and the run of a skip's measurement-only slots (flyer():
events.EventStepper._fly_batch), which in one call does per slot what _slot does in Python --
the plant's truth and the epoch's model (roe.propagate1_entries, roe.chief_at1_entries), the due
filters' updates with their own streams' draws, GNC-046's regrown test by the Frobenius bound,
the Transfer's orbit_reached check (gnc.transfer_error) -- and hands back a slot where anything
else may happen. Event stepping stays exactly the 1 Hz run (tests/sim/test_events.py, which
also checks the compiled slots are flown there).
"""
from __future__ import annotations

import os
from typing import Any

_KERNEL: Any = None
_PREDICT: Any = None
_FLY: Any = None
_CLEAR: Any = None
_TRIED = False


def kernel() -> Any:
    """The compiled update, or None (numba missing, or VISORS_LOGIC_NO_JIT=1). Imported and
    compiled (or loaded from the cache) on the first call only."""
    global _KERNEL, _PREDICT, _FLY, _CLEAR, _TRIED
    if not _TRIED:
        _TRIED = True
        if os.environ.get("VISORS_LOGIC_NO_JIT", "") not in ("", "0"):
            return None
        try:
            _KERNEL, _PREDICT, _FLY, _CLEAR = _compile()
        except ImportError:
            _KERNEL = _PREDICT = _FLY = _CLEAR = None
    return _KERNEL


def predictor() -> Any:
    """The compiled time update alone (gnc.Navigation._propagate), or None as kernel()."""
    kernel()
    return _PREDICT


def clearance() -> Any:
    """GNC-046's clearance (safety.rn_margin_clear_core) compiled, or None as kernel()."""
    kernel()
    return _CLEAR


def flyer() -> Any:
    """The compiled run of a skip's measurement-only slots (events.EventStepper._fly_batch), or
    None as kernel()."""
    kernel()
    return _FLY


def _compile() -> Any:
    import numpy as np

    from ._kalman_kernel import clearance, fly, predict, update

    # loaded from numba's cache (or compiled, ~2 s) now, not at the first measurement: a
    # campaign's workers forked after warm-up start with it
    m = np.zeros(14)
    m[0] = m[3] = 1.0
    m[12] = 7.0e6
    update(m, m, np.eye(6), np.zeros(6), np.zeros((6, 6)), 1.0, np.ones(6), np.zeros(6), np.zeros(6))
    predict(m, np.eye(6), np.zeros(6), np.zeros((6, 6)), 1.0)
    two = np.stack([m, m])  # (the pair's two filters)
    fly(np.zeros(24), np.zeros(6), np.array([0.0, 0.0, -1.0, 0.0, 0.0, 10.0, 60.0, 1.0, 1.0, 5.0]), two,
        np.zeros(2), np.zeros(2), np.stack([np.eye(6)] * 2), np.zeros((2, 6)), np.zeros((2, 6, 6)), np.ones(6),
        np.zeros(2), np.zeros(2), np.zeros((2, 1, 6)), np.zeros(2, dtype=np.int64), np.zeros(2, dtype=np.int64),
        np.empty(1), np.empty((2, 1, 6, 6)), np.zeros((2, 1), dtype=np.bool_), np.zeros(2, dtype=np.bool_),
        np.zeros((2, 6)), np.zeros(2))
    clearance(0.0, 1e-4, 0.0, 1e-4, 0.0, 1e-12, 7.0e6, 86400.0, 5.0, 3.0, 0.0, 0.0, 21600.0, 0.0, 1.0, 1e-3,
              1e-6, 1.0, 1.0, 1.0, 1.0, 1.0, 1e-6, 0.0, 0.0)
    return update, predict, fly, clearance
