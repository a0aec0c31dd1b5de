"""Linear time-invariant models: x' = A x + B u, y = C x + D u, with named slots.

A :class:`LinearModel` comes from :meth:`vdyn_casadi.models.model.Model.linearise` (exact AD
Jacobians of the nonlinear model) or from the book's closed forms. It knows the names of its
states, inputs and outputs, so gains and sub-systems are taken by name.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np


@dataclass(frozen=True)
class LinearModel:
    """A named state-space model (SI units; the operating point and parameters carried)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    x_names: tuple[str, ...]
    u_names: tuple[str, ...]
    y_names: tuple[str, ...]
    x0: np.ndarray | None = None
    u0: np.ndarray | None = None
    p: Mapping[str, float] = field(default_factory=dict)

    def _idx(self, names: tuple[str, ...], which, what: str) -> list[int]:
        if which is None:
            return list(range(len(names)))
        if isinstance(which, str):
            which = [which]
        out = []
        for w in which:
            if w not in names:
                raise KeyError(f"no {what} named {w!r} (known: {', '.join(names)})")
            out.append(names.index(w))
        return out

    def select(self, inputs=None, outputs=None) -> "LinearModel":
        """The sub-system from the named inputs to the named outputs."""
        iu = self._idx(self.u_names, inputs, "input")
        iy = self._idx(self.y_names, outputs, "output")
        return LinearModel(A=self.A, B=self.B[:, iu], C=self.C[iy, :], D=self.D[np.ix_(iy, iu)],
                           x_names=self.x_names, u_names=tuple(self.u_names[i] for i in iu),
                           y_names=tuple(self.y_names[i] for i in iy), x0=self.x0, u0=self.u0,
                           p=self.p)

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A [1/s], sorted by decreasing real part."""
        s = np.linalg.eigvals(self.A)
        return s[np.lexsort((-s.imag, -s.real))]

    def is_stable(self) -> bool:
        """True when every eigenvalue has a negative real part."""
        return bool(np.all(self.eigenvalues().real < 0))

    def steady_state_gain(self, input: str, output: str) -> float:
        """Static gain dy/du = D - C A^-1 B for one input and one output.

        Raises ``ValueError`` when A is singular (no unique steady state, e.g. at the critical
        speed) -- never a silently infinite gain.
        """
        iu = self._idx(self.u_names, input, "input")[0]
        iy = self._idx(self.y_names, output, "output")[0]
        try:
            xs = np.linalg.solve(self.A, self.B[:, iu])
        except np.linalg.LinAlgError:
            raise ValueError("A is singular: no unique steady state (critical speed?)") from None
        return float(self.D[iy, iu] - self.C[iy, :] @ xs)

    def as_dict(self) -> dict[str, Any]:
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
                "D": self.D.tolist(), "x_names": list(self.x_names),
                "u_names": list(self.u_names), "y_names": list(self.y_names)}
