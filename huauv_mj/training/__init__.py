"""Training: learned policies on the Gymnasium tasks.

- :mod:`~huauv_mj.training.train`: SB3 PPO/SAC training, resumable; loading a policy file;
- :mod:`~huauv_mj.training.bonus`: the training reward's dense bonus;
- :mod:`~huauv_mj.training.curve`: the learning curve (``curve.csv``, ``curve.png``);
- :mod:`~huauv_mj.training.baselines`: the committed policies, scored beside the classical ones;
- :mod:`~huauv_mj.training.table`: the learning table (docs/learning.md), scored now.
"""
