"""QP samples on disk: the filter's real QPs, for ``baselines/bench_solvers.py`` and tests."""
from __future__ import annotations

import numpy as np

from .problem import QPProblem

__all__ = ["load_samples", "save_samples"]


def save_samples(path, problems: list[QPProblem]) -> None:
    """Dump QPs to ``.npz`` (format in ``baselines/bench_solvers.py``): P (N,n,n), q (N,n),
    G (N,M,n), h (N,M), A (N,Pm,n), b (N,Pm), lb, ub (N,n), m (N,), p (N,) with
    M = max m, Pm = max p; rows beyond m[i] / p[i] are zero padding."""
    N, n = len(problems), problems[0].n
    M, Pm = max(pb.m for pb in problems), max(pb.p for pb in problems)
    out = {"P": np.zeros((N, n, n)), "q": np.zeros((N, n)), "G": np.zeros((N, M, n)),
           "h": np.zeros((N, M)), "A": np.zeros((N, Pm, n)), "b": np.zeros((N, Pm)),
           "lb": np.zeros((N, n)), "ub": np.zeros((N, n)),
           "m": np.array([pb.m for pb in problems]), "p": np.array([pb.p for pb in problems])}
    for i, pb in enumerate(problems):
        for k in ("P", "q", "lb", "ub"):
            out[k][i] = getattr(pb, k)
        out["G"][i, : pb.m], out["h"][i, : pb.m] = pb.G, pb.h
        out["A"][i, : pb.p], out["b"][i, : pb.p] = pb.A, pb.b
    np.savez_compressed(path, **out)


def load_samples(path) -> list[QPProblem]:
    """Inverse of :func:`save_samples` (``m`` / ``p`` optional: all rows used)."""
    d = np.load(path)
    N, M, Pm = d["q"].shape[0], d["G"].shape[1], d["A"].shape[1]
    ms = d["m"] if "m" in d else np.full(N, M)
    ps = d["p"] if "p" in d else np.full(N, Pm)
    return [QPProblem(d["P"][i], d["q"][i], d["G"][i, : ms[i]], d["h"][i, : ms[i]],
                      d["A"][i, : ps[i]], d["b"][i, : ps[i]], d["lb"][i], d["ub"][i])
            for i in range(N)]
