"""The QP layer of eq. (30): one problem type, one solver front end, its backends.

* :mod:`.problem` — :class:`QPProblem`, :class:`QPResult` (the data of eq. 30 and of its solution).
* :mod:`.solver` — :class:`QPSolver` (stages, relaxation, fallback; the module docstring is the manual).
* :mod:`.check` — verification of a candidate solution (primal feasibility, box, finiteness).
* :mod:`.kkt` — certified active-set guesses (stage 0).
* :mod:`.backend_daqp`, :mod:`.backend_clarabel`, :mod:`.backend_qpsolvers` — the backends.
* :mod:`.samples` — files of real filter QPs for the solver benchmark.
"""
from .solver import (
    CORRECTIONS,
    DEFAULT_SOLVER,
    SOLVERS,
    STAGES,
    QPProblem,
    QPResult,
    QPSolver,
    resolve_solver,
)

__all__ = ["CORRECTIONS", "DEFAULT_SOLVER", "SOLVERS", "STAGES", "QPProblem", "QPResult", "QPSolver", "resolve_solver"]
