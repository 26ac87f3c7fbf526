"""Experiments: the paper's manoeuvres, their metrics, and campaigns over draws.

- :mod:`~huauv_mj.experiments.scenarios`: the manoeuvres and their references;
- :mod:`~huauv_mj.experiments.metrics`: overshoot, settling, RMSE and the rest;
- :mod:`~huauv_mj.experiments.runs`: :func:`run` one scenario, :func:`mission` (the main job);
- :mod:`~huauv_mj.experiments.plots`: the mission's figures;
- :mod:`~huauv_mj.experiments.campaign`: Monte Carlo draws and jobs, and the campaigns' engine
  (:func:`~huauv_mj.experiments.campaign.run_pieces`);
- :mod:`~huauv_mj.experiments.sweep`: a campaign run and summarised (local, batch or Ray);
- :mod:`~huauv_mj.experiments.claims`: the paper's claims over seeded draws;
- :mod:`~huauv_mj.experiments.claims_report`: the claims' statistics and verdicts;
- :mod:`~huauv_mj.experiments.seas`: crossing the surface in irregular seas;
- :mod:`~huauv_mj.experiments.rotor_surface`, :mod:`~huauv_mj.experiments.immersion`: the
  rotors' surface effects and the immersion curves, as figures;
- :mod:`~huauv_mj.experiments.fluid_check`: ``huauv fluid-check`` (with
  :mod:`~huauv_mj.experiments.fluid_runs`, its runs; :mod:`~huauv_mj.experiments.fluid_sampling`,
  its independent immersion; :mod:`~huauv_mj.experiments.fluid_declared`, a model's own
  instance);
- :mod:`~huauv_mj.experiments.tables`: percentiles, Wilson intervals, CSV and Markdown.
"""

from huauv_mj.experiments.runs import mission, run

__all__ = ["mission", "run"]
