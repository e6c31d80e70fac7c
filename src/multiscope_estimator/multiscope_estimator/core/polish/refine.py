"""Deterministic refinement of the filter's pose pair on the kept pokes (a local least-squares polish).

The particle filter scores pairs with a stochastic CPF measurement, and its particles end 0.6-0.8 mm apart with
errors several times that; most wrong answers are search failures (the truth scores better). Here the estimate is
polished by ``scipy.optimize.least_squares`` on a deterministic contact model of every kept poke, starting from the
filter's point estimate and its best pair. The residuals, per poke and per object, are
``problem.PolishProblem``'s (its docstring lists them): the touch's gap, the best contact candidate's
distance to both arms' lines of action and its friction-cone violation, a prior term toward the filter's estimate,
and with a ``GripperModel`` the grasp's validity.

Where the polished cost says the pokes are not explained, wider starts are tried (``refine_pair``): the last
accepted pair, pairs the pokes build (``polish/starts.py``), tool poses about the reference, the prior's valid
grasps, and prior-wide pairs under a looser prior term.

Written here rather than taken from a library: the search strategy is this filter's; the solver is SciPy's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from multiscope_estimator.core.geometry.grasp import GripperModel
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import wrap_angle
from multiscope_estimator.core.polish.config import RefineConfig
from multiscope_estimator.core.polish.problem import PokeData, PolishProblem

Array = NDArray[np.float64]
LOOSE_PRIOR = 10.0  # the prior term's widening for the prior-wide pair starts (``_global_pair``)


@dataclass(frozen=True)
class Refined:
    """The polished pair: tool and probe ``(x, z, theta)``, costs, residual evaluations, wider starts tried.

    ``line_rel``: the relative wrench offset the line tolerance allowed (``line_offset_share``); ``noise_cost``:
    the part of ``cost`` that offset is expected to leave even at the truth (``PolishProblem.noise_cost``; 0
    without one).
    """

    tool: Array
    probe: Array
    cost: float
    cost_start: float
    evaluations: int
    retried: bool = False
    line_rel: float = 0.0
    noise_cost: float = 0.0


def _polish(problem: PolishProblem, start: Array, config: RefineConfig) -> tuple[Array, float]:
    """Least squares from ``start`` (6,) for ``config.passes`` passes; the result and its cost."""
    scale = np.array([1e-3, 1e-3, 1e-2, 1e-3, 1e-3, 1e-2])
    x = np.asarray(start, dtype=np.float64)
    values = np.zeros(0)
    for _ in range(config.passes):
        problem.select(x)
        sol = least_squares(
            problem.residuals,
            x,
            jac=problem.jacobian,
            x_scale=scale,
            max_nfev=config.max_evaluations,
            ftol=config.tolerance,
            xtol=config.tolerance,
            gtol=config.tolerance,
        )
        x, values = sol.x, sol.fun  # the residuals at x, on the last pass's samples: ``problem.cost(x)``'s
    return x, 0.5 * float(np.sum(np.square(values)))


def _polish_from(
    problem: PolishProblem, starts: Sequence[Array], best_x: Array, best_cost: float, config: RefineConfig
) -> tuple[Array, float]:
    """The lowest-cost result of the polish from each start, or ``best_x`` where none is lower."""
    for start in starts:
        x, cost = _polish(problem, start, config)
        if cost < best_cost:
            best_x, best_cost = x, cost
    return best_x, best_cost


def _screen(problem: PolishProblem, starts: Sequence[Array], config: RefineConfig) -> list[Array]:
    """The ``retry_keep`` starts that one short pass (``retry_screen_evaluations``) takes lowest, moved there."""
    if config.retry_screen_evaluations == 0:
        return list(starts)
    short = replace(config, passes=1, max_evaluations=config.retry_screen_evaluations)
    moved = sorted((_polish(problem, start, short) for start in starts), key=lambda m: m[1])  # stable
    return [x for x, _ in moved[: config.retry_keep]]


def _loose(config: RefineConfig) -> RefineConfig:
    """``config`` with the prior term's tolerances ``LOOSE_PRIOR`` times wider (the prior-wide starts' polish)."""
    (a, b, c), (d, e, f) = config.prior_sigma_tool, config.prior_sigma_probe
    k = LOOSE_PRIOR
    return replace(config, prior_sigma_tool=(k * a, k * b, k * c), prior_sigma_probe=(k * d, k * e, k * f))


def _global_pair(
    tool: ObjectModel,
    probe: ObjectModel,
    pokes: Sequence[PokeData],
    pairs: Array,
    config: RefineConfig,
    gripper: GripperModel | None,
    counted: PolishProblem,
) -> tuple[Array, float]:
    """The best of ``pairs`` (n, 6) polished with a loose prior term, polished again about itself; its cost there.

    The loose term (the tolerances times ``LOOSE_PRIOR``, about the filter's estimate) keeps a start from sliding
    far along what no poke sees while letting it travel across the prior; the second polish puts the usual term
    about the result, so its cost is comparable with the other starts' (data plus a prior term about the answer's
    own reference).
    """
    loose = _loose(config)
    wide = PolishProblem(tool, probe, pokes, counted.ref, loose, gripper)
    kept = _screen(wide, list(pairs), loose)
    x, _ = _polish_from(wide, kept, kept[0], np.inf, loose)
    counted.evaluations += wide.evaluations
    return _polish_about(tool, probe, pokes, x, config, gripper, counted)


def _polish_about(
    tool: ObjectModel,
    probe: ObjectModel,
    pokes: Sequence[PokeData],
    x: Array,
    config: RefineConfig,
    gripper: GripperModel | None,
    counted: PolishProblem,
) -> tuple[Array, float]:
    """``x`` (6,) polished with the prior term about itself, and its cost there (evaluations counted on ``counted``)."""
    own = PolishProblem(tool, probe, pokes, np.asarray(x, dtype=np.float64), config, gripper)
    result = _polish(own, own.ref, config)
    counted.evaluations += own.evaluations
    return result


def _polish_contact_start(
    tool: ObjectModel,
    probe: ObjectModel,
    pokes: Sequence[PokeData],
    start: Array,
    config: RefineConfig,
    gripper: GripperModel | None,
    counted: PolishProblem,
) -> tuple[Array, float]:
    """A start the pokes built (6,) polished about itself, first with the loose prior term where ``contact_loose``."""
    if config.contact_loose:
        loose = replace(_loose(config), passes=config.contact_loose_passes)
        wide = PolishProblem(tool, probe, pokes, np.asarray(start, dtype=np.float64), loose, gripper)
        start, _ = _polish(wide, wide.ref, loose)
        counted.evaluations += wide.evaluations
    return _polish_about(tool, probe, pokes, start, config, gripper, counted)


def _screen_contact(
    tool: ObjectModel,
    probe: ObjectModel,
    pokes: Sequence[PokeData],
    starts: Array,
    config: RefineConfig,
    gripper: GripperModel | None,
    counted: PolishProblem,
) -> Array:
    """The ``contact_keep`` of the pokes' starts (n, 6) that one short loose pass about each takes lowest, unmoved.

    All of them, in their order, where ``contact_keep`` is 0 or not below their number, or the screen is off
    (``retry_screen_evaluations`` 0). A kept start is returned as built, so its full polish
    (``_polish_contact_start``) is the one it gets without the screen.
    """
    if config.contact_keep == 0 or len(starts) <= config.contact_keep or config.retry_screen_evaluations == 0:
        return starts
    evaluations = config.contact_screen_evaluations or config.retry_screen_evaluations
    short = replace(_loose(config), passes=1, max_evaluations=evaluations)
    costs = [_polish_about(tool, probe, pokes, start, short, gripper, counted)[1] for start in starts]
    keep = np.argsort(np.array(costs), kind="stable")[: config.contact_keep]
    return starts[np.sort(keep)]


def explaining_pairs(
    tool: ObjectModel,
    probe: ObjectModel,
    pokes: Sequence[PokeData],
    reference: Array,
    pairs: Array,
    config: RefineConfig,
    gripper: GripperModel | None = None,
) -> tuple[Array, Array]:
    """Each of ``pairs`` (n, 6) polished as a prior-wide start of ``refine_pair``; the results (m, 6), their costs (m,).

    Each start is polished with the prior term ``LOOSE_PRIOR`` times looser about ``reference`` and then about
    itself: the pose pairs the pokes leave possible, one per basin the starts fall into. With ``answer_keep`` (0:
    every start, m = n), each start first gets one short pass (``retry_screen_evaluations``) and only the
    ``answer_keep`` lowest-cost are polished in full (m = ``answer_keep``), as ``_global_pair`` screens its starts.
    Angles wrapped. The competing answers of ``MultiScope`` (``ActionResult.answers``).
    """
    loose = _loose(config)
    wide = PolishProblem(tool, probe, pokes, np.asarray(reference, dtype=np.float64), loose, gripper)
    starts = np.asarray(pairs, dtype=np.float64).reshape(-1, 6)
    if 0 < config.answer_keep < len(starts):
        starts = np.stack(_screen(wide, list(starts), replace(loose, retry_keep=config.answer_keep)))
    out, costs = [], []
    for start in starts:
        x, _ = _polish(wide, start, loose)
        x, cost = _polish_about(tool, probe, pokes, x, config, gripper, wide)
        x = x.copy()
        x[[2, 5]] = wrap_angle(x[[2, 5]])
        out.append(x)
        costs.append(cost)
    return np.asarray(out, dtype=np.float64).reshape(-1, 6), np.asarray(costs, dtype=np.float64)


def refine_pair(
    tool: ObjectModel,
    probe: ObjectModel,
    pokes: Sequence[PokeData],
    reference: Array,
    starts: Sequence[Array],
    config: RefineConfig,
    rng: np.random.Generator | None = None,
    gripper: GripperModel | None = None,
    draw_tools: Callable[[int], Array] | None = None,
    draw_pairs: Callable[[int], Array] | None = None,
    previous: Array | None = None,
    draw_contact: Callable[[Sequence[PokeData], Array, float], Array] | None = None,
) -> Refined:
    """Polish from every start (6,) toward the pokes' contact model with the prior at ``reference`` (6,).

    Returns the start with the lowest final cost (0.5 sum of squared residuals) and the cost at ``reference``.
    With ``rng``, a final cost above ``retry_cost_per_poke`` per poke (the data are not explained) polishes again
    from ``retry_starts`` tool poses drawn uniformly within ``retry_half_width_tool`` of the reference's (the best
    ``retry_keep`` of them after a short screening pass), and where it is still above, from ``global_starts`` tool
    poses ``draw_tools(n)`` returns (the prior's valid grasps), and where it is above still, from
    ``global_pair_starts`` pairs (n, 6) ``draw_pairs(n)`` returns, polished with the prior term
    ``LOOSE_PRIOR`` times looser and then about the result. ``previous`` (6,), the last update's accepted pair, is
    polished about itself first where the cost is above the bound and pair starts are on (an answer found once is
    not searched for again while it explains the pokes). Before the wider starts, where the cost exceeds
    ``contact_cost_per_poke`` per poke, the first ``contact_starts`` pairs ``draw_contact(pokes, probe reference,
    line_rel)`` builds from the pokes are each polished about themselves. With ``gripper``, invalid grasps are
    penalised.
    """
    ref = np.asarray(reference, dtype=np.float64)
    problem = PolishProblem(tool, probe, pokes, ref, config, gripper)
    problem.select(ref)
    cost_start = problem.cost(ref)
    best_x, best_cost = _polish_from(problem, starts, ref, cost_start, config)
    retried = False
    bound = config.retry_cost_per_poke * len(pokes)
    if config.noise_allowance:  # what the pokes leave unexplained beyond the cost their wrench offset explains
        bound += problem.noise_cost(best_x)

    def retry(tools: Array) -> None:
        """Screen and polish from tool starts ``tools`` (n, 3), the probe at the reference's; keep a lower cost."""
        nonlocal best_x, best_cost, retried
        more = [np.concatenate([t, ref[3:]]) for t in tools]
        best_x, best_cost = _polish_from(problem, _screen(problem, more, config), best_x, best_cost, config)
        retried = True

    if previous is not None and config.global_pair_starts > 0 and best_cost > bound:
        x, cost = _polish_about(tool, probe, pokes, previous, config, gripper, problem)
        if cost < best_cost:
            best_x, best_cost = x, cost
    if draw_contact is not None and config.contact_starts > 0 and best_cost > config.contact_cost_per_poke * len(pokes):
        built = draw_contact(pokes, ref[3:], problem.line_rel)[: config.contact_starts]
        for start in _screen_contact(tool, probe, pokes, built, config, gripper, problem):
            x, cost = _polish_contact_start(tool, probe, pokes, start, config, gripper, problem)
            if cost < best_cost:
                best_x, best_cost = x, cost
        retried = True
    if rng is not None and config.retry_starts > 0 and best_cost > bound:
        half = np.array(config.retry_half_width_tool)
        retry(ref[:3] + rng.uniform(-half, half, size=(config.retry_starts, 3)))
    if draw_tools is not None and config.global_starts > 0 and best_cost > bound:
        retry(draw_tools(config.global_starts))
    if draw_pairs is not None and config.global_pair_starts > 0 and best_cost > bound:
        x, cost = _global_pair(tool, probe, pokes, draw_pairs(config.global_pair_starts), config, gripper, problem)
        if cost < best_cost:
            best_x, best_cost = x, cost
        retried = True
    best_x = best_x.copy()
    best_x[[2, 5]] = wrap_angle(best_x[[2, 5]])
    noise = problem.noise_cost(best_x)
    return Refined(best_x[:3], best_x[3:], best_cost, cost_start, problem.evaluations, retried, problem.line_rel, noise)
