# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
What a learner does with what it has received, decided without ROS; the node only applies it.

Two decisions: :func:`decide_run` when a map, start, goal, setting or get_plan request comes
(wait, keep the run, refuse, done at once, or train), and :func:`decide_end` when a run ends
(the state to say, and the exit code of a scripted run); and the lines that say them
(:func:`run_line`, :func:`progress_line`, :func:`summary_line`). docs/layout.md draws the flow.
"""

from dataclasses import dataclass
import enum
from typing import List, Optional, Tuple

from aeq_ros.core.maps.endpoints import PlanError
from aeq_ros.core.maps.grid import Cell
from aeq_ros.core.maps.scenes import draw_path
from aeq_ros.core.serving.session import MapInput, PlanningSession, PoseInput, RunStart

REAL_MAPS_HINT = 'on a real map the settings of msg_configs/learner_real_maps.yaml find one'
DRAWN_COLUMNS = 80  # a summary draws the path on grids at most this wide (a terminal's)


class Action(enum.Enum):
    """What the node does next."""

    WAIT = 'wait'  # a map, start or goal is missing: say which
    KEEP = 'keep'  # the inputs are the current run's: it goes on (or its plan stands)
    REFUSE = 'refuse'  # no run can start: say why, answer any request with an empty plan
    DONE = 'done'  # a run that needs no training (start == goal, a finished checkpoint)
    TRAIN = 'train'  # a run began: train it on the timer


@dataclass(frozen=True)
class Decision:
    """An action, the line that says it, and what comes with it."""

    action: Action
    message: str
    plan: Optional[List[Cell]] = None  # DONE: the plan to publish
    first_episode: int = 0  # TRAIN: the episode it resumed at (0: fresh)
    warnings: Tuple[str, ...] = ()  # e.g. a checkpoint that could not be used, and why
    errors: Tuple[str, ...] = ()  # e.g. a checkpoint path that can never be used


def decide_run(session: PlanningSession, map_input: Optional[MapInput],
               start: Optional[PoseInput], goal: Optional[PoseInput], why: str,
               answering: bool) -> Decision:
    """
    Decide what the learner does after ``why`` (a new map, a get_plan request...), and begin it.

    ``answering``: a get_plan request waits for this decision, so a missing input refuses it
    at once instead of waiting. The inputs are taken every time, as unknown_is_free or
    robot_radius may have changed.
    """
    session.set_inputs(map_input, start, goal)
    missing = session.missing()
    if missing and answering:  # e.g. an empty start frame before any start
        return Decision(Action.REFUSE, f'cannot plan after {why}: no {" and no ".join(missing)} '
                        'yet')
    if missing:
        return Decision(Action.WAIT, f'waiting for {", ".join(missing)}')
    if session.unchanged():  # e.g. the same map republished
        return Decision(Action.KEEP, f'{why}: the same as the current run, kept')
    try:
        run = session.begin()
    except PlanError as error:
        return Decision(Action.REFUSE, f'cannot plan after {why}: {error}')
    warnings = (f'checkpoint not used: {run.checkpoint_note}',) if run.checkpoint_note else ()
    errors = (f'checkpoint not used: {run.checkpoint_error}',) if run.checkpoint_error else ()
    message = run_line(session, run, why, with_optimum=not answering)
    if run.trivial:
        return Decision(Action.DONE, message, [session.start], warnings=warnings, errors=errors)
    if not session.training:  # resumed from a checkpoint of a finished run
        return Decision(Action.DONE, message, session.trainer.final_path(), warnings=warnings,
                        errors=errors)
    return Decision(Action.TRAIN, message, first_episode=run.resumed_from or 0,
                    warnings=warnings, errors=errors)


@dataclass(frozen=True)
class Ending:
    """How a run ended: its summary, the problem to say (None: it planned), the exit code."""

    summary: str
    problem: Optional[str]
    exit_code: int


def decide_end(session: PlanningSession) -> Ending:
    """Say how the session's run ended; a scripted learner exits with ``exit_code``."""
    summary = summary_line(session)
    failure = session.failure()
    if failure:  # e.g. TIMEOUT: the time budget ran out before any path
        return Ending(summary, f'finished without a plan: {failure}; {REAL_MAPS_HINT}', 1)
    return Ending(summary, None, 0)


def run_line(session: PlanningSession, run: RunStart, why: str,
             with_optimum: bool = True) -> str:
    """
    Describe in one line how a run starts: how, after what, from where to where.

    ``with_optimum`` false leaves the optimum out (a request waits for the answer: the least-cost
    search that gives it comes after, in the summary).
    """
    config, planning = session.config, session.planning
    how = (f'resumed from checkpoint at episode {run.resumed_from}'
           if run.resumed_from is not None else
           f'warm, from the last Q-table, greedy with probability {config.epsilon}'
           if run.warm else 'from what it learned of this map and goal' if run.kept
           else 'fresh')
    text = (f'{config.algorithm} run {run.run_id} starts {how} after {why}: '
            f'{session.start} -> {session.goal} (row, column from the top)')
    if with_optimum:
        text += ', optimum not computed on a map this large' if session.optimal_length is None \
            else f', {optimum_words(session)} {session.optimal_length} moves'
    if planning is not None and (planning.factor > 1 or planning.radius_cells > 0):
        text += f'; {planning.describe()}'
    if session.derived_note:
        text += f'; {session.derived_note}'
    return text


def optimum_words(session: PlanningSession) -> str:
    """Name the optimum a run is compared with: least-cost with costs or diagonals."""
    planning, config = session.planning, session.config
    costed = config.connectivity == 8 or (
        config.inflation_radius > 0 and planning is not None and planning.costs is not None)
    return 'least-cost path' if costed else 'shortest path'


def progress_line(session: PlanningSession) -> str:
    """Describe a long run's progress in one line."""
    trainer = session.trainer
    done = trainer.results(range(max(0, trainer.episode - session.config.success_window),
                                 trainer.episode))
    rate = sum(result.success for result in done) / len(done) if done else 0.0
    best = trainer.best_greedy_path()
    budget = trainer.config.max_training_s
    left = f', {max(0.0, budget - trainer.elapsed_s):.1f} s of the time budget left' \
        if budget > 0 else ''
    return (f'run {session.run_id}: episode {trainer.episode} of at most '
            f'{trainer.config.episodes}, success rate {rate:.2f} over the last '
            f'{len(done)}, best path so far '
            f'{"none" if best is None else f"{len(best) - 1} moves"} (optimum '
            f'{session.optimal_length}){left}')


def summary_line(session: PlanningSession) -> str:
    """Describe a finished run: episodes, greedy path against the optimum, convergence."""
    trainer = session.trainer
    if trainer is None:
        return f'run {session.run_id}: the start is the goal, the plan is one pose'
    path = trainer.final_path()
    length = 'no path to the goal' if path is None else \
        f'{len(path) - 1} moves from {path[0]} to {path[-1]}'
    text = (f'run {session.run_id} finished {trainer.episode} episodes: greedy path {length} '
            f'(optimum {session.optimal_length}), converged at episode '
            f'{trainer.convergence_episode}; {trainer.stop_reason} after '
            f'{trainer.elapsed_s:.3f} s of training and {trainer.setup_s:.3f} s of setup')
    if trainer.grid.cols <= DRAWN_COLUMNS:  # small enough to read in a terminal
        text += '\n' + draw_path(trainer.grid, path)
    return text
