"""``huauv suite bench``: baseline returns on every task, and environment steps per second.

Policies: zero, random, the pid and robust controllers (:mod:`huauv_mj.suite.policies`),
and the learned ones committed under ``baselines/TASK_ALGO/policy.zip`` (ppo, sac), run
deterministically. Each is scored over seeds 0 .. episodes-1 by the mean and standard
deviation of its return and its success rate: the share of episodes that end within 5 cm
(``TARGET_BOUND``) of the target.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from huauv_mj import suite
from huauv_mj.core.progress import bar
from huauv_mj.suite import huauv
from huauv_mj.suite.policies import POLICIES

__all__ = ["classical", "episode", "evaluate", "steps_per_second", "table"]


def episode(task: str, factory: Callable, seed: int) -> tuple[float, bool]:
    """One episode's return and success, in the action space the factory acts in (its
    ``action`` and ``residual_law`` attributes; the rotors without)."""
    kwargs = {"random": seed, "action": getattr(factory, "action", "rotors"),
              "residual_law": getattr(factory, "residual_law", "robust")}  # fmt: skip
    env = suite.load(task, task_kwargs=kwargs)
    try:
        policy = factory(env.action_spec(), seed)
        ts, total = env.reset(), 0.0
        while not ts.last():
            ts = env.step(policy(ts))
            total += ts.reward
        physics = env.physics
        end = float(huauv.distance(env.task.target(physics), physics.position()))
        return total, end <= huauv.TARGET_BOUND
    finally:
        env.physics.free()


Policies = Callable[[str], dict[str, Callable]]  # task -> {name: policy factory}


def classical(_task: str) -> dict[str, Callable]:
    """The policies every task has: zero, random and the classical controllers."""
    return dict(POLICIES)


def evaluate(
    tasks: Sequence[str], episodes: int, policies: Policies = classical, progress: bool = True
) -> dict[tuple[str, str], tuple[float, float, float]]:
    """Mean and standard deviation of the episode return, and the success rate, over seeds
    0 .. episodes-1, for each of ``policies(task)`` on each task."""
    out = {}
    todo = [(task, name, factory) for task in tasks for name, factory in policies(task).items()]
    with bar(len(todo) * episodes, "suite bench", progress, unit="episode") as shown:
        for task, name, factory in todo:
            runs = []
            for seed in range(episodes):
                runs.append(episode(task, factory, seed))
                shown.update(1)
            returns = [r for r, _ in runs]
            out[(task, name)] = (float(np.mean(returns)), float(np.std(returns)),
                                 float(np.mean([ok for _, ok in runs])))  # fmt: skip
    return out


def steps_per_second(env, steps: int = 3000, seed: int = 0) -> float:
    """Environment steps per second under uniform random actions (resets not timed)."""
    spec = env.action_spec()
    rng = np.random.default_rng(seed)
    actions = rng.uniform(spec.minimum, spec.maximum, (steps, *spec.shape))
    env.reset()
    elapsed = 0.0
    for a in actions:
        t = time.perf_counter()
        ts = env.step(a)
        elapsed += time.perf_counter() - t
        if ts.last():
            env.reset()
    return steps / elapsed


def cartpole_steps_per_second(steps: int = 3000) -> float:
    from dm_control import suite as dm_suite

    env = dm_suite.load("cartpole", "swingup", task_kwargs={"random": 0})
    return steps_per_second(env, steps)


def table(
    tasks: Sequence[str],
    episodes: int,
    steps: int = 3000,
    policies: Policies = classical,
    progress: bool = True,
) -> str:
    """The Markdown tables that ``huauv suite bench`` prints: the scores of ``policies`` and
    the environment's steps per second."""
    scores = evaluate(tasks, episodes, policies, progress)
    names = list(dict.fromkeys(n for _, n in scores))
    lines = [
        f"Mean episode return ± std over {episodes} seeds (reward per step in [0, 1]), and "
        "the share of episodes ending within 5 cm of the target:",
        "",
        "| task | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for task in tasks:
        cells = []
        for n in names:
            if (task, n) not in scores:
                cells.append("-")
                continue
            mean, std, ok = scores[(task, n)]
            cells.append(f"{mean:.1f} ± {std:.1f} ({100 * ok:.0f} %)")
        lines.append(f"| {task} | " + " | ".join(cells) + " |")
    reference = cartpole_steps_per_second(steps)
    lines += [
        "",
        f"Environment steps per second (random actions; dm_control cartpole/swingup: "
        f"{reference:.0f} in the same run):",
        "",
        "| task | steps/s | ratio to cartpole |",
        "|---|---|---|",
    ]
    for task in tasks:
        env = suite.load(task, task_kwargs={"random": 0})
        rate = steps_per_second(env, steps)
        env.physics.free()
        lines.append(f"| {task} | {rate:.0f} | {rate / reference:.2f} |")
    return "\n".join(lines) + "\n"
