"""The learners' training reward: the task's reward plus a dense, always-positive bonus.

``huauv suite train`` trains on

    r_train = r_task + BONUS / (1 + d + SPIN |w|)

with d the distance to the target [m] after the step (the environment's ``info["distance"]``),
|w| the norm of the body angular velocity [rad/s] (the observation's ``angular_velocity``)
and r_task the task's reward (:func:`huauv_mj.suite.huauv.reward`). Everything a learner is
scored on (the training curves, ``run.json``'s return, ``huauv suite bench``) is the task's
reward alone: :class:`Bonus` wraps the environment *outside* SB3's ``Monitor``.

Why: the task's reward is about 3e-4 at the typical 1 m start distance (it scores holding the
target), so an exploring policy sees no gradient and PPO and SAC stay at the zero policy's
return (trained without the bonus: 2-5 % of the classical hover return). The
bonus is dense (it grows all the way in, 0.5 at 1 m, 1 on the target) and positive
everywhere, so that staying in the world always pays and leaving it (which terminates the
episode) never does; the spin term makes a calm vehicle pay more than a tumbling one.

How it was found (PPO with :data:`~huauv_mj.training.train.HYPERPARAMETERS` but gamma 0.99, on the
22-value observation without its body-frame fields, hover_air, one seed, deterministic
evaluation on the held-out seeds 1000-1002 every 0.1 M steps; the search scripts are not in
the repository): a penalty
``0.5 - 0.3 d - 0.01 |w|`` turns negative beyond 1.7 m, so the learner ended its episodes
sooner (return 10-20 after 0.4 M steps); potential-based shaping
``gamma Phi(s') - Phi(s)`` with ``Phi = 20 exp(-d)`` gives nothing for surviving far from the
target (return 15-25 after 0.8 M); ``1 / (1 + d)`` learned (return 600 at 1 M steps) but
stalled there for 1 M more, its vehicle flipping after 6-7 s of holding; ``1 / (1 + d + 0.1
|w|)`` reached 742 at 1 M steps, all episodes full length. The bonus is not potential-based,
so it changes what is optimal, but it peaks where the task's reward does (on the target, at
rest): both say "hold the target".
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from huauv_mj.gym.env import FIELDS

__all__ = ["BONUS", "DESCRIPTION", "SPIN", "Bonus", "bonus"]

BONUS = 1.0  # the bonus on the target at rest (per step)
SPIN = 0.1  # m per rad/s: a turn rate of 1 rad/s costs what 0.1 m of distance does
DESCRIPTION = f"task + {BONUS:g} / (1 + distance + {SPIN:g} |w|)"  # as run.json records it
SPIN_FIELD = FIELDS["angular_velocity"]  # where the flat observation holds w


def bonus(distance: float, spin: float = 0.0) -> float:
    """BONUS / (1 + d + SPIN |w|): 1 on the target at rest, 0.5 at 1 m, 0.09 at 10 m (the
    arena's edge); ``spin`` is |w| [rad/s]."""
    return BONUS / (1.0 + distance + SPIN * spin)


class Bonus(gymnasium.Wrapper):
    """Adds :func:`bonus` of ``info["distance"]`` and the observed |w| to every step's reward."""

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        spin = float(np.linalg.norm(obs[SPIN_FIELD]))
        return obs, float(reward) + bonus(info["distance"], spin), terminated, truncated, info
