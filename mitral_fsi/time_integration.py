"""Backward differentiation formulas (BDF) as one small component shared by every physics.

The forms see a time derivative only as ``bdf.rate(y, history)``: a UFL expression whose coefficients are
``fem.Constant`` objects. Changing the step size or the order changes those constants, never the compiled
forms, so a variable-step, variable-order BDF with error control can replace this class behind the same
interface (``rate``, ``rate_of_arrays``, ``begin_step``, ``accept``).

Coefficients (variable step, ratio w = dt_n / dt_{n-1}):
    BDF1:  y' ~ (y_{n+1} - y_n) / dt_n
    BDF2:  y' ~ ((1+2w)/(1+w) y_{n+1} - (1+w) y_n + w^2/(1+w) y_{n-1}) / dt_n
which for constant steps (w = 1) is the classical (3 y_{n+1} - 4 y_n + y_{n-1}) / (2 dt). The first step of
BDF2 is a BDF1 step (no y_{n-1} yet).
"""
from __future__ import annotations

import numpy as np
from petsc4py import PETSc
from dolfinx import fem

HISTORY_LENGTH = 2  # values kept behind the current one: y_n, y_{n-1}


class BDF:
    def __init__(self, mesh, max_order: int, dt: float):
        if max_order not in (1, 2):
            raise ValueError(f"BDF order {max_order} is not implemented (1 or 2)")
        self.max_order = max_order
        self.dt = fem.Constant(mesh, PETSc.ScalarType(dt))
        self._coefficients = [fem.Constant(mesh, PETSc.ScalarType(0.0)) for _ in range(HISTORY_LENGTH + 1)]
        self._accepted_steps = 0
        self._previous_dt: float | None = None
        self.begin_step(dt)

    @property
    def order(self) -> int:
        return min(self.max_order, self._accepted_steps + 1)

    def coefficients(self, dt: float) -> np.ndarray:
        """(c0, c1, c2) with y' ~ (c0 y_{n+1} + c1 y_n + c2 y_{n-1}) / dt for the next step of size dt."""
        if self.order == 1:
            return np.array([1.0, -1.0, 0.0])
        w = dt / self._previous_dt
        return np.array([(1.0 + 2.0 * w) / (1.0 + w), -(1.0 + w), w * w / (1.0 + w)])

    def begin_step(self, dt: float) -> None:
        """Set the constants for a step of size dt (called again with a smaller dt on a retry)."""
        self.dt.value = dt
        for constant, value in zip(self._coefficients, self.coefficients(dt)):
            constant.value = value

    def accept(self) -> None:
        """The step just solved is kept: it becomes history (the physics shift their own arrays)."""
        self._previous_dt = float(self.dt.value)
        self._accepted_steps += 1

    def rate(self, current, history):
        """UFL expression of dy/dt at the new time level from ``current`` and ``history = [y_n, y_{n-1}]``."""
        c = self._coefficients
        return (c[0] * current + c[1] * history[0] + c[2] * history[1]) / self.dt

    def rate_of_arrays(self, current: np.ndarray, history: list[np.ndarray]) -> np.ndarray:
        """The same derivative for dof arrays (for rates that are stored, such as the solid velocity)."""
        c = [float(k.value) for k in self._coefficients]
        return (c[0] * current + c[1] * history[0] + c[2] * history[1]) / float(self.dt.value)
