"""Training with Stable-Baselines3 (the [rl] extra): a smoke run, resuming, loading, the
committed baselines' returns, and bad input."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import requires

from huauv_mj.cli.parser import main
from huauv_mj.core.errors import ParameterError
from huauv_mj.gym.env import FIELDS, OBS_SIZE, HuauvEnv
from huauv_mj.suite import score
from huauv_mj.training import baselines

try:
    import stable_baselines3  # noqa: F401

    from huauv_mj.training import train as learn

    HAVE_SB3 = True
except ImportError:  # pragma: no cover - the test command installs [rl]
    HAVE_SB3 = False

pytestmark = requires(HAVE_SB3, "stable-baselines3 is not installed (the [rl] extra)")
COMMITTED = sorted(baselines.BASELINES.glob("*/run.json"))


@pytest.fixture(scope="module")
def hover_air_run(tmp_path_factory):
    """A 500-step PPO run on hover_air, trained once for the tests that only read it (a test
    that changes it works on a copy)."""
    out = tmp_path_factory.mktemp("learn") / "hover_air"
    learn.train("hover_air", "ppo", 500, 0, out, progress=False)
    return out


def test_ppo_trains_2000_steps_saves_resumes_and_loads(tmp_path, monkeypatch):
    import tempfile

    scratch = tmp_path / "tmp"  # the temporary directory, where SB3's logger makes folders
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    out = tmp_path / "ppo"
    assert main(["suite", "train", "hover_air", "--steps", "2000", "--out", str(out),
                 "--quiet"]) == 0  # fmt: skip
    run = json.loads((out / "run.json").read_text())
    assert run["task"] == "hover_air" and run["algo"] == "ppo" and run["steps"] >= 2000
    assert "suite train hover_air --steps 2000" in run["command"]
    curve = (out / "curve.csv").read_text().splitlines()
    assert curve[0] == "timesteps,return,length,wall_s" and len(curve) > 5
    first = run["steps"]
    assert main(["suite", "train", "hover_air", "--steps", str(first + 2000), "--out",
                 str(out), "--quiet"]) == 0  # fmt: skip
    again = json.loads((out / "run.json").read_text())
    assert again["steps"] >= first + 2000  # continued from the checkpoint
    assert len((out / "curve.csv").read_text().splitlines()) > len(curve)
    model = baselines.load_policy(out / "policy.zip", "hover_air")
    action, _ = model.predict(np.zeros(OBS_SIZE), deterministic=True)
    assert action.shape == (8,)
    assert not list(scratch.glob("SB3-*"))  # neither the new run nor the resumed one littered


def test_a_policy_for_another_task_is_refused(hover_air_run):
    out = hover_air_run
    with pytest.raises(ParameterError, match="trained for another task"):
        baselines.load_policy(out / "policy.zip", "hover_water")  # another observation space
    with pytest.raises(ParameterError, match="trained for 'hover_air', not for 'takeoff'"):
        baselines.load_policy(out / "policy.zip", "takeoff")  # the same target box
    assert main(["suite", "bench", "--tasks", "hover_water", "--episodes", "1",
                 "--policy", str(out / "policy.zip")]) == 2  # fmt: skip


def test_a_policy_of_another_observation_layout_is_refused(tmp_path):
    """A policy saved for a 22-value observation (without the body-frame fields)."""
    import gymnasium

    sb3 = baselines.sb3()  # imports SB3 as the package does (torch's triton kept out)
    env = HuauvEnv("hover_air")
    space = env.observation_space
    box = gymnasium.spaces.Box(space.low[:22], space.high[:22], dtype=space.dtype)
    old = gymnasium.wrappers.TransformObservation(env, lambda o: o[:22], box)
    sb3.PPO("MlpPolicy", old, n_steps=64, device="cpu").save(tmp_path / "old.zip")
    old.close()
    with pytest.raises(ParameterError, match="observes 22 values, not the 28 of this version"):
        baselines.load_policy(tmp_path / "old.zip", "hover_air")


@pytest.mark.parametrize("argv,needle", [
    (["orbit", "--steps", "10"], "unknown task 'orbit'"),
    (["hover_air", "--algo", "ddpg", "--steps", "10"], "unknown algorithm 'ddpg'"),
    (["hover_air", "--steps", "0"], "must be >= 1, got '0'"),
    (["hover_air", "--steps", "10", "--gamma", "1.5"], "gamma must lie in (0, 1), got 1.5"),
])  # fmt: skip
def test_bad_training_input_exits_2_and_names_the_value(argv, needle, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(["suite", "train", *argv, "--out", str(tmp_path / "x")]))
    assert exc.value.code == 2 and needle in capsys.readouterr().err


def test_an_unwritable_out_exits_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code = main(["suite", "train", "hover_air", "--steps", "10", "--out", str(blocker / "d")])
    assert code == 2 and "cannot write there" in capsys.readouterr().err


@pytest.mark.parametrize("run_json", COMMITTED, ids=[p.parent.name for p in COMMITTED])
def test_each_committed_policy_scores_its_recorded_return(run_json: Path):
    """5 seeded episodes (seeds 0-4, dm_control's task, deterministic actions): within 10 %
    of the mean return recorded beside the policy (docs/learning.md's figure comes from there), or
    within 0.5 of it for a policy that scores about nothing (10 % of 0 is no tolerance)."""
    run = json.loads(run_json.read_text())
    factory = baselines.from_file(run_json.parent / "policy.zip", run["task"])
    returns = [score.episode(run["task"], factory, seed)[0] for seed in range(5)]
    recorded = run["eval_return_5"]
    mean = float(np.mean(returns))
    assert math.isclose(mean, recorded, rel_tol=0.10, abs_tol=0.5), (returns, recorded)


def test_a_rerun_with_another_task_is_refused_and_resume_skips_a_checkpoint_without_stats(
    tmp_path, hover_air_run
):
    import shutil

    out = shutil.copytree(hover_air_run, tmp_path / "r")
    with pytest.raises(ParameterError, match="holds a ppo run on 'hover_air', not sac on 'dive'"):
        learn.train("dive", "sac", 1000, 0, out, progress=False)
    default = learn.HYPERPARAMETERS["ppo"]["gamma"]
    with pytest.raises(ParameterError, match=f"holds a run with gamma {default}, not 0.9"):
        learn.train("hover_air", "ppo", 1000, 0, out, progress=False, gamma=0.9)
    (out / "checkpoints" / "step_999999.zip").write_bytes(b"torn")  # its stats never written
    assert learn._latest(out / "checkpoints")[0] < 999999


def test_bench_policy_defaults_to_the_policys_own_task(hover_air_run, capsys):
    policy = hover_air_run / "policy.zip"
    assert main(["suite", "bench", "--episodes", "1", "--policy", str(policy)]) == 0
    table = capsys.readouterr().out
    assert "| hover_air |" in table and "| dive |" not in table and "file" in table


def test_the_learner_gets_the_bonus_and_the_curve_records_the_tasks_reward(tmp_path):
    from huauv_mj.training.bonus import bonus

    venv = learn.vec_envs("hover_air", "ppo", 0, tmp_path, 0, None, 0.99, "dummy")
    try:
        env = venv.venv.envs[0]  # Bonus(Monitor(HuauvEnv)), one of the learner's eight
        plain = HuauvEnv("hover_air")
        obs, _ = env.reset(seed=5)
        same, _ = plain.reset(seed=5)
        assert np.array_equal(obs, same)
        rng = np.random.default_rng(1)
        shaped_sum = task_sum = 0.0
        for _ in range(2000):
            action = rng.uniform(-1, 1, 8).astype(np.float32)
            obs, shaped, terminated, truncated, info = env.step(action)
            _, task, *_ = plain.step(action)
            spin = float(np.linalg.norm(obs[FIELDS["angular_velocity"]]))
            assert shaped == pytest.approx(task + bonus(info["distance"], spin), abs=1e-12)
            shaped_sum, task_sum = shaped_sum + shaped, task_sum + task
            if terminated or truncated:
                break
        assert terminated or truncated
        # what Monitor wrote for the episode (the curve's source) is the task's return alone
        assert info["episode"]["r"] == pytest.approx(task_sum, abs=1e-5)
        assert shaped_sum > task_sum + 0.09 * info["episode"]["l"]  # the bonus was paid
        plain.close()
    finally:
        venv.close()


@pytest.mark.slow  # 20-45 s on 2 cores: run by CI with -m slow
def test_gamma_is_recorded_kept_on_resume_and_a_run_on_another_reward_is_refused(tmp_path):
    from huauv_mj.training.bonus import DESCRIPTION

    out = tmp_path / "g"
    assert learn.HYPERPARAMETERS["ppo"]["gamma"] != 0.98
    learn.train("hover_air", "ppo", 500, 0, out, progress=False, gamma=0.98)
    run = json.loads((out / "run.json").read_text())
    assert run["hyperparameters"]["gamma"] == 0.98 and run["training_reward"] == DESCRIPTION
    assert baselines.load_policy(out / "policy.zip", "hover_air").model.gamma == 0.98
    learn.train("hover_air", "ppo", run["steps"] + 500, 0, out, progress=False)  # no --gamma
    again = json.loads((out / "run.json").read_text())
    assert again["hyperparameters"]["gamma"] == 0.98  # kept
    assert again["earlier"] == [{k: run[k] for k in ("steps", "wall_s", "command",
                                                      "eval_return_5")}]  # fmt: skip
    with pytest.raises(ParameterError, match="holds a run with gamma 0.98, not 0.99"):
        learn.train("hover_air", "ppo", 5000, 0, out, progress=False, gamma=0.99)
    own = out / "training.json"
    recorded = json.loads(own.read_text())
    assert recorded["observation"] == OBS_SIZE
    # a run on the task's reward alone, of this observation
    own.write_text(json.dumps({"task": "hover_air", "algo": "ppo", "observation": OBS_SIZE}))
    with pytest.raises(ParameterError, match="trained on the reward 'task'"):
        learn.train("hover_air", "ppo", 5000, 0, out, progress=False)
    # a run of the 22-value observation (its training.json records no observation size):
    # refused by name, not by VecNormalize's shape check on loading its statistics
    del recorded["observation"]
    own.write_text(json.dumps(recorded))
    older = f"22-value observation .*, not this version's {OBS_SIZE}"
    with pytest.raises(ParameterError, match=older):
        learn.train("hover_air", "ppo", 5000, 0, out, progress=False)


def test_the_learning_table_is_the_committed_runs():
    """Each row of the learning table (docs/learning.md): the steps, wall minutes and return of its
    run.json (huauv_mj.training.table writes the rows from there)."""
    import re

    readme = (Path(__file__).resolve().parents[1] / "docs" / "learning.md").read_text()
    rows = re.findall(r"^\| (\w+) \| ([\w-]+) \| (\w+) \| ([\d,]+) steps, (\d+) min \| "
                      r"([\d.]+) \| \d+% \| ([\d.]+|-)(?: \(\d+%\))? \|", readme, re.M)  # fmt: skip
    assert sorted((t, n) for t, n, *_ in rows) == sorted(
        (json.loads(p.read_text())["task"], p.parent.name.split("_")[-1]) for p in COMMITTED
    )
    for task, learner, action, steps, minutes, ret, second in rows:
        folder = baselines.BASELINES / f"{task}_{learner}"
        run = json.loads((folder / "run.json").read_text())
        assert action == run.get("action", "rotors")
        if second != "-":
            assert float(second) == round(
                json.loads((folder / "seed1" / "run.json").read_text())["eval_return_5"], 1
            )
        assert int(steps.replace(",", "")) == run["steps"]
        assert int(minutes) == round(run["wall_s"] / 60)
        assert float(ret) == round(run["eval_return_5"], 1)


def test_the_learning_table_heads_the_page_and_names_an_unknown_task():
    """huauv_mj.training.table: its header is the page's, and an unknown task is refused by
    name before anything is scored."""
    from huauv_mj.training.table import HEADER, learning_table

    page = (Path(__file__).resolve().parents[1] / "docs" / "learning.md").read_text()
    assert f"<!-- generated: learning -->\n{HEADER}" in page
    with pytest.raises(ParameterError, match="unknown task 'swim'; tasks: hover_air"):
        learning_table(["hover_air", "swim"])
