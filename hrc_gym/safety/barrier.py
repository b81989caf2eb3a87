"""Constraint rows and the zeroing-barrier base class (paper eqs. (14)-(16), (19)).

Every constraint set returns :class:`Rows`: ``A τ + a >= 0`` (inequality) or
``A τ + a = 0`` (equality), together with the quantities behind them so that one set
of numbers feeds the QP, ``info``, the metrics and the plots.

:class:`ZeroingBarrier` turns a barrier ``h(x, t)`` with ``ḣ = L_g h τ + (L_f h + ∂h/∂t)``
into the rows of eq. (19): ``A = L_g h``, ``a = L_f h + ∂h/∂t + λ h``. A subclass only
implements :meth:`ZeroingBarrier.terms`.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from hrc_gym._trusted import trusted
from hrc_gym.safety.context import SafetyContext


@dataclass(frozen=True)
class Rows:
    """``A τ + a >= 0`` (``equality=False``) or ``= 0``, one label per row.

    ``info`` maps names (e.g. ``"h"``, ``"d"``, ``"v"``, ``"v_bar"``) to per-row arrays.
    ``A`` and ``a`` are converted to float64 arrays and shape-checked on construction
    (``ValueError``); :class:`ZeroingBarrier` builds its rows without that, from its own
    float64 arrays.
    """

    A: np.ndarray
    a: np.ndarray
    labels: tuple[str, ...]
    equality: bool = False
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        a = np.asarray(self.a, dtype=np.float64).reshape(-1)
        A = np.asarray(self.A, dtype=np.float64)
        if A.ndim != 2 or A.shape[0] != a.shape[0]:
            raise ValueError(f"Rows: A must be (m, n) with m = len(a) = {a.shape[0]}, got shape {A.shape}")
        if len(self.labels) != a.shape[0]:
            raise ValueError(f"Rows: {a.shape[0]} rows but {len(self.labels)} labels")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "a", a)

    @property
    def m(self) -> int:
        return int(self.a.shape[0])

    @staticmethod
    def empty(n: int, equality: bool = False) -> "Rows":
        return Rows(A=np.zeros((0, n)), a=np.zeros(0), labels=(), equality=equality)

    def residual(self, tau: np.ndarray) -> np.ndarray:
        return self.A @ tau + self.a

    def controllable(self) -> "Rows":
        """These inequality rows without those that no torque changes (``A_i = 0``), ``info``
        kept whole. Such a row (eq. 19 with ``L_g h_i = 0``) constrains no ``τ``: it holds for
        every torque or for none, decided by the rest of the system alone — the TV-ZCBF rows of
        the UR5e's shoulder capsule, which lies on the base joint's axis (``J ≡ 0``), have
        ``a_i < 0`` whenever the hand accelerates toward it faster than ``λ h_i`` (measured in
        the contact sweep: a hand pushed by the forearm at 2-10 m/s², the shoulder 3-35 cm
        away with ``h`` = 0.11-0.33 m/s, made 41 of the sweep's 49 ``relaxed`` steps). In a QP
        it can only make the problem infeasible, never change its solution."""
        if self.equality:
            raise ValueError("Rows.controllable: for inequality rows only (a zero equality row is a contradiction)")
        keep = self.A.any(axis=1)
        if keep.all():
            return self
        idx = np.flatnonzero(keep)
        return trusted(Rows, A=self.A[idx], a=self.a[idx], labels=tuple(self.labels[i] for i in idx),
                       equality=False, info=self.info)


class ZeroingBarrier(ABC):
    """Base of the TV-ZCBF sets: rows ``A = L_g h``, ``a = L_f h + ∂h/∂t + λ h`` (eq. 19).

    Args:
        lam: the class-K gain ``λ`` of eq. (15) (1/s; paper: 10).
    """

    def __init__(self, lam: float):
        if not (np.isfinite(lam) and lam > 0):
            raise ValueError(f"barrier gain lam must be positive, got {lam}")
        self.lam = float(lam)

    @abstractmethod
    def terms(self, ctx: SafetyContext) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...], dict]:
        """Return ``(h (m,), L_g h (m, n), L_f h + ∂h/∂t (m,), labels, info)``: float64 arrays
        and a fresh ``info`` dict (the rows take ownership of it)."""

    def rows(self, ctx: SafetyContext) -> Rows:
        h, Lg, drift, labels, info = self.terms(ctx)
        info["h"] = h
        return trusted(Rows, A=Lg, a=drift + self.lam * h, labels=labels, equality=False, info=info)

    @staticmethod
    def h_dot(rows: Rows, tau: np.ndarray, lam: float) -> np.ndarray:
        """Predicted ``ḣ = A τ + a - λ h`` under torque ``τ``."""
        return rows.A @ tau + rows.a - lam * rows.info["h"]
