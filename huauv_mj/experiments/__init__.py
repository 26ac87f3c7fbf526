"""Experiments: the paper's manoeuvres, their metrics, and campaigns over draws.

- :mod:`~huauv_mj.experiments.scenarios`: the manoeuvres and their references;
- :mod:`~huauv_mj.experiments.metrics`: overshoot, settling, RMSE and the rest;
- :mod:`~huauv_mj.experiments.runs`: :func:`run` one scenario, :func:`mission` (the main job);
- :mod:`~huauv_mj.experiments.plots`: the mission's figures;
- :mod:`~huauv_mj.experiments.campaign`: Monte Carlo draws and jobs;
- :mod:`~huauv_mj.experiments.sweep`: a campaign run and summarised (local, batch or Ray);
- :mod:`~huauv_mj.experiments.claims`: the paper's claims over seeded draws;
- :mod:`~huauv_mj.experiments.claims_report`: the claims' statistics and verdicts;
- :mod:`~huauv_mj.experiments.tables`: percentiles, Wilson intervals, CSV and Markdown.
"""

from huauv_mj.experiments.runs import mission, run

__all__ = ["mission", "run"]
