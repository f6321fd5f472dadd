"""The search: a global differential evolution, then a local SLSQP polish; the reference runs.

1. **Global**: :func:`scipy.optimize.differential_evolution` over the bounds, seeded, with
   ``vectorized=True`` so each generation's population is one call to
   :meth:`~suspension_ros.tuning.evaluate.Evaluator.evaluate` (every variant of a generation
   run together, the unit a batch simulator vectorises over). Constraints are a
   :class:`scipy.optimize.NonlinearConstraint` on the scaled per-road values
   (:func:`~suspension_ros.tuning.objective.constraint_values`), not a penalty: differential
   evolution then ranks by Lampinen's rules (feasible beats infeasible, between feasible the
   objective, between infeasible the violation), so no penalty weight has to be guessed against
   objectives of any unit, and the constraint and objective calls of one generation share its
   runs (the evaluator remembers them). Its own polish is off; the next step does that.
2. **Local**: :func:`scipy.optimize.minimize` with ``method='SLSQP'`` from the global best, in
   coordinates scaled to [0, 1] over the bounds, the objective divided by its value there, with
   the same constraints (SLSQP takes them directly: a sequential quadratic programme, for a few
   smooth constraints). Gradients are forward differences of step :attr:`TuneOptions.fd_step`
   of each range, all N neighbours of a point run as one population: the runs are deterministic
   (seeded roads), so the step only has to stay well above the loop's round-off and below the
   scale on which the objective curves. The polished point replaces the global one only if it
   is better: feasible where the global one is not, or feasible too and lower (a constraint
   counts as met within :data:`~suspension_ros.tuning.specs.FEASIBILITY_TOLERANCE` of its
   scale).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import NonlinearConstraint, differential_evolution, minimize

from suspension_ros.tuning.evaluate import Evaluator, Outcome
from suspension_ros.tuning.objective import (
    constraint_bounds,
    constraint_values,
    objective_values,
)
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import TuningError

__all__ = [
    'PolishReport',
    'References',
    'TuneOptions',
    'TuneResult',
    'check_references',
    'is_feasible',
    'reference_runs',
    'total_violation',
    'tune',
]


@dataclass(frozen=True)
class TuneOptions:
    """Settings of the two optimisers.

    Attributes
    ----------
    seed : int
        Seed of the differential evolution (its initial population and mutations).
    popsize : int
        Population members per tuned parameter (scipy's ``popsize``: S = popsize N).
    maxiter : int
        Generations at most after the initial population.
    tol : float
        Relative convergence tolerance of the differential evolution (scipy's ``tol``: it
        stops when the population's objectives spread less than ``tol`` times their mean).
        Smaller than scipy's 0.01 because a comfort objective often changes by only a few
        per cent over the whole range, and 0.01 then stops at the initial population.
    polish : bool
        Whether to run the local SLSQP polish.
    polish_maxiter : int
        SLSQP iterations at most.
    polish_ftol : float
        SLSQP's tolerance on the objective divided by its value at the global best.
    fd_step : float
        Finite-difference step of the polish, a fraction of each parameter's range.
    init : str
        Initial population of the differential evolution (``'latinhypercube'``, ``'sobol'``,
        ``'halton'``, ``'random'``).
    """

    seed: int = 0
    popsize: int = 8
    maxiter: int = 15
    tol: float = 1e-3
    polish: bool = True
    polish_maxiter: int = 30
    polish_ftol: float = 1e-7
    fd_step: float = 1e-3
    init: str = 'latinhypercube'


@dataclass(frozen=True)
class PolishReport:
    """What the local polish did: whether it ran and was kept, SLSQP's message, iterations."""

    ran: bool
    accepted: bool
    message: str
    iterations: int = 0


@dataclass(frozen=True)
class TuneResult:
    """The tuned point and how it was found.

    Attributes
    ----------
    x : ndarray, shape (N,)
        The tuned parameter values.
    objective : float
        Its objective (+inf if a run failed).
    feasible : bool
        Whether it meets every constraint on every road.
    outcomes : tuple of Outcome
        Its run on each road (R,).
    global_x : ndarray, shape (N,)
        The best point of the differential evolution.
    global_objective : float
        Its objective.
    generations : int
        Generations the differential evolution ran.
    global_message : str
        Why it stopped.
    polish : PolishReport
        What the polish did.
    evaluations : int
        Distinct parameter vectors evaluated (the reference runs not counted).
    simulations : int
        Runs simulated (vectors times roads, the reference runs included).
    notes : tuple of str
        Things the user should know (a parameter that changes nothing, an infeasible result).
    """

    x: np.ndarray
    objective: float
    feasible: bool
    outcomes: tuple[Outcome, ...]
    global_x: np.ndarray
    global_objective: float
    generations: int
    global_message: str
    polish: PolishReport
    evaluations: int
    simulations: int
    notes: tuple[str, ...] = ()


def total_violation(problem: TuningProblem, outcomes: tuple[Outcome, ...]) -> float:
    """Sum of the scaled constraint violations of one vector's outcomes (0: feasible)."""
    g = constraint_values(problem, [outcomes])[0]
    lb, ub = constraint_bounds(problem)
    return float(np.sum(np.maximum(lb - g, 0.0) + np.maximum(g - ub, 0.0)))


def is_feasible(problem: TuningProblem, outcomes: tuple[Outcome, ...]) -> bool:
    """Whether one vector ran on every road and met every constraint there.

    Each constraint within :data:`~suspension_ros.tuning.specs.FEASIBILITY_TOLERANCE` of its
    scale (:meth:`~suspension_ros.tuning.specs.Constraint.satisfied`).
    """
    if any(o.metrics is None for o in outcomes):
        return False
    return all(c.satisfied(o.value(c.key)) for c in problem.constraints for o in outcomes)


def _population(x: np.ndarray) -> np.ndarray:
    """The vectorised (N, S) or a single (N,) as a population (S, N)."""
    x = np.asarray(x, dtype=float)
    return x.T if x.ndim == 2 else x[None, :]


class _PolishFailed(Exception):
    """A run of the polish failed (the point or a neighbour): the polish is given up."""


def tune(
    problem: TuningProblem,
    evaluator: Evaluator,
    options: TuneOptions = TuneOptions(),
    *,
    x0: np.ndarray | None = None,
    progress: Callable[[str], None] | None = None,
) -> TuneResult:
    """Minimise the problem's objective under its constraints: global search, then polish.

    Parameters
    ----------
    problem : TuningProblem
        What to tune.
    evaluator : Evaluator
        Runs the populations (its memory and history keep every point evaluated).
    options : TuneOptions
        Optimiser settings.
    x0 : ndarray, shape (N,), optional
        A point the initial population includes (the starting point), inside the bounds.
    progress : callable, optional
        Called with one line per generation and for the polish.
    """
    say = progress or (lambda _line: None)
    lo, hi = problem.lower, problem.upper

    def objective(x: np.ndarray) -> np.ndarray:
        return objective_values(problem, evaluator.evaluate(_population(x)))

    constraints: tuple[NonlinearConstraint, ...] = ()
    lb, ub = constraint_bounds(problem)
    if problem.constraints:

        def g(x: np.ndarray) -> np.ndarray:
            return constraint_values(problem, evaluator.evaluate(_population(x))).T

        constraints = (NonlinearConstraint(g, lb, ub),)

    generation = 0

    def report(intermediate_result: object) -> None:
        nonlocal generation
        generation += 1
        best = float(getattr(intermediate_result, 'fun', math.nan))
        where = (
            f'best objective {best:.6g}'
            if math.isfinite(best)
            else 'no member meets every constraint yet'
        )
        say(
            f'generation {generation}: {where}, {len(evaluator.history)} points, '
            f'{evaluator.simulations} runs'
        )

    found = differential_evolution(
        objective,
        bounds=list(zip(lo, hi)),
        maxiter=options.maxiter,
        popsize=options.popsize,
        tol=options.tol,
        rng=options.seed,
        callback=report,
        polish=False,
        init=options.init,
        updating='deferred',
        vectorized=True,
        constraints=constraints,
        x0=x0,
    )
    global_x = np.asarray(found.x, dtype=float)
    global_outcomes = evaluator.evaluate(global_x[None, :])[0]
    global_f = float(objective_values(problem, [global_outcomes])[0])
    best = (global_x, global_f, global_outcomes)
    polish = PolishReport(False, False, 'not asked for')
    if options.polish:
        polish, polished = _polish(problem, evaluator, options, global_x, global_f, say)
        if polished is not None and _better(problem, polished, best):
            best = polished
            polish = PolishReport(True, True, polish.message, polish.iterations)
    x, f, outcomes = best
    notes = []
    values = [objective_values(problem, [p.outcomes])[0] for p in evaluator.history]
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) > 1 and max(finite) == min(finite):
        notes.append(
            f'the objective is {finite[0]:.6g} at every one of the {len(finite)} points '
            'evaluated: the tuned parameters change nothing here (does the scenario use them? '
            'e.g. a controller gain with another controller type)'
        )
    span = problem.upper - problem.lower
    for p, value, low, high, width in zip(problem.params, x, problem.lower, problem.upper, span):
        side = (
            'lower'
            if value <= low + 1e-9 * width
            else 'upper'
            if value >= high - 1e-9 * width
            else None
        )
        if side is not None:
            notes.append(
                f'{p.label} = {value:g} is on its {side} bound: the optimum may lie beyond it '
                '(widen the bounds if the parameter may go there)'
            )
    feasible = is_feasible(problem, outcomes)
    if not feasible:
        notes.append(
            'no point met every constraint on every road; the result is the least violating '
            'one: widen the bounds or relax the constraints'
        )
    return TuneResult(
        x=x,
        objective=f,
        feasible=feasible,
        outcomes=outcomes,
        global_x=global_x,
        global_objective=global_f,
        generations=int(found.nit),
        global_message=str(found.message),
        polish=polish,
        evaluations=len(evaluator.history),
        simulations=evaluator.simulations,
        notes=tuple(notes),
    )


def _better(
    problem: TuningProblem,
    a: tuple[np.ndarray, float, tuple[Outcome, ...]],
    b: tuple[np.ndarray, float, tuple[Outcome, ...]],
) -> bool:
    """Whether a beats b: feasible over infeasible, then the lower objective (or violation)."""
    fa, fb = is_feasible(problem, a[2]), is_feasible(problem, b[2])
    if fa != fb:
        return fa
    if fa:
        return a[1] < b[1]
    return total_violation(problem, a[2]) < total_violation(problem, b[2])


def _polish(
    problem: TuningProblem,
    evaluator: Evaluator,
    options: TuneOptions,
    x_start: np.ndarray,
    f_start: float,
    say: Callable[[str], None],
) -> tuple[PolishReport, tuple[np.ndarray, float, tuple[Outcome, ...]] | None]:
    """SLSQP from ``x_start`` in unit coordinates; the report and the polished point (or None)."""
    lo, span = problem.lower, problem.upper - problem.lower
    n = len(lo)
    scale = abs(f_start) if math.isfinite(f_start) and f_start != 0.0 else 1.0
    h = options.fd_step

    def to_x(u: np.ndarray) -> np.ndarray:
        return lo + np.clip(u, 0.0, 1.0) * span

    def run(us: np.ndarray) -> list[tuple[Outcome, ...]]:
        outcomes = evaluator.evaluate(to_x(np.atleast_2d(us)))
        if any(o.metrics is None for row in outcomes for o in row):
            raise _PolishFailed
        return outcomes

    def neighbours(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        steps = np.where(u + h <= 1.0, h, -h)  # backward at the upper bound
        return steps, np.vstack([u, u[None, :] + np.diag(steps)])

    def f(u: np.ndarray) -> float:
        return float(objective_values(problem, run(u))[0]) / scale

    def df(u: np.ndarray) -> np.ndarray:
        steps, points = neighbours(u)
        values = objective_values(problem, run(points)) / scale
        return (values[1:] - values[0]) / steps

    def g(u: np.ndarray) -> np.ndarray:
        return constraint_values(problem, run(u))[0]

    def dg(u: np.ndarray) -> np.ndarray:
        steps, points = neighbours(u)
        values = constraint_values(problem, run(points))
        return ((values[1:] - values[0]) / steps[:, None]).T

    lb, ub = constraint_bounds(problem)
    constraints = [NonlinearConstraint(g, lb, ub, jac=dg)] if problem.constraints else []
    u0 = np.clip((x_start - lo) / span, 0.0, 1.0)
    try:
        found = minimize(
            f,
            u0,
            jac=df,
            method='SLSQP',
            bounds=[(0.0, 1.0)] * n,
            constraints=constraints,
            options={'maxiter': options.polish_maxiter, 'ftol': options.polish_ftol},
        )
    except _PolishFailed:
        say('polish: a run near the global best failed; the global best is kept')
        return PolishReport(True, False, 'a run of the polish failed'), None
    x = to_x(np.asarray(found.x, dtype=float))
    outcomes = evaluator.evaluate(x[None, :])[0]
    value = float(objective_values(problem, [outcomes])[0])
    say(f'polish: {found.message} after {found.nit} iterations, objective {value:.6g}')
    return PolishReport(True, False, str(found.message), int(found.nit)), (x, value, outcomes)


#: The reference runs: ``passive`` and ``start`` -> (outcome per road, x or None).
References = dict[str, tuple[tuple[Outcome, ...], np.ndarray | None]]


def reference_runs(problem: TuningProblem, evaluator: Evaluator) -> References:
    """The passive and the starting point's runs on every road, as one batch per road.

    Returns ``{'passive': (outcomes, None), 'start': (outcomes, x or None)}``: the starting
    point is each road's scenario as given (its x when every road agrees on it, else None); the
    passive reference is :meth:`~suspension_ros.tuning.problem.TuningProblem.passive`.
    """
    roads = range(len(problem.roads))
    per_road = [[problem.passive(r), problem.scenario(r)] for r in roads]
    results = evaluator.run_scenarios(per_road)
    starts = [problem.start_values(r) for r in roads]
    same = all(np.array_equal(s, starts[0]) for s in starts)
    return {
        'passive': (tuple(results[r][0] for r in roads), None),
        'start': (tuple(results[r][1] for r in roads), starts[0] if same else None),
    }


def check_references(problem: TuningProblem, references: References) -> None:
    """Refuse a problem whose starting point cannot be measured.

    Raises
    ------
    TuningError
        The starting point's run failed on a road, or a metric of the objective or the
        constraints has no value there (a spectral metric on a run shorter than 25 s, a bump
        stop time without bump stops, air or oil consumed with another actuator).
    """
    outcomes, _ = references['start']
    keys = [t.key for t in problem.objective] + [c.key for c in problem.constraints]
    for path, outcome in zip(problem.roads, outcomes):
        if outcome.metrics is None:
            raise TuningError(f'{path}: the starting point does not run: {outcome.error}')
        missing = [k for k in dict.fromkeys(keys) if not math.isfinite(outcome.value(k))]
        if missing:
            raise TuningError(
                f'{path}: {", ".join(missing)} has no value for this run (spectral metrics need '
                'runs of 25 s and more, bump stop times bump stops, air or oil consumed that '
                'actuator; docs/analysis.md); pick other metrics'
            )
