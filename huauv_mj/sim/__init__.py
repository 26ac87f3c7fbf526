"""Simulation: one vehicle or many, under a controller at its rate.

A run, for one vehicle or for many, is one pipeline (:mod:`~huauv_mj.sim.episode`), with
the stepping engine passed in:

============================  ==========================================================
stage                         where it lives
============================  ==========================================================
prepare the plant             :func:`huauv_mj.physics.model.load_model` (one vehicle);
                              :func:`~huauv_mj.sim.batch.plant_model` (a batch's)
place each vehicle            :func:`~huauv_mj.sim.episode.place`
a stretch, repeated           :func:`~huauv_mj.sim.episode.stretch`, over an engine:
                              :class:`~huauv_mj.sim.run_loops.OneEngine` (``mj_step``)
                              or :class:`~huauv_mj.sim.batch_parts.Part` (``mujoco.batch``)
- tabulate the references     the engine's ``prepare``:
                              :meth:`~huauv_mj.sim.control_loop.ControlLoop.prepare`
- gate contacts               the engine's ``gate``:
                              :meth:`~huauv_mj.sim.contact_gate.ContactGate.far`
- step, updates inside        the engine's ``step``; the update
                              (:mod:`~huauv_mj.sim.control_update`) in ``mjcb_control``,
                              from the rate divider (:mod:`huauv_mj.physics.native`)
- take the rows               the engine's ``take_rows``: the rows the update wrote
- check them                  :func:`~huauv_mj.sim.episode.first_bad_row`
check the last state          :func:`~huauv_mj.sim.episode.final_cause`
assemble the log              :func:`~huauv_mj.sim.episode.assemble` (schema:
                              :mod:`~huauv_mj.sim.log`)
============================  ==========================================================

:class:`~huauv_mj.sim.simulation.Simulation` raises
:class:`~huauv_mj.sim.episode.SimulationDiverged` where its vehicle diverges;
:class:`~huauv_mj.sim.batch.BatchSimulation` records each vehicle's cause and time in its
:class:`~huauv_mj.sim.batch_parts.Outcome` and runs the others on. Both run the same
stages, so their logs are equal bit for bit (``tests/test_batch.py``). An open-loop run
(rotor commands from Python) steps row by row instead (:func:`~huauv_mj.sim.run_loops.python_rows`).

The modules:

- :mod:`~huauv_mj.sim.episode`: the pipeline and the per-vehicle rules, written once;
- :mod:`~huauv_mj.sim.simulation`: :class:`Simulation`, one vehicle with its fluid;
- :mod:`~huauv_mj.sim.run_loops`: one vehicle's engine and its open-loop rows;
- :mod:`~huauv_mj.sim.control_loop`: :class:`ControlLoop`, the controller at its rate;
- :mod:`~huauv_mj.sim.control_update`: the control loop's update, compiled or in Python;
- :mod:`~huauv_mj.sim.python_law`: a user's controller whose ``update`` is Python, in the
  compiled loop;
- :mod:`~huauv_mj.sim.batch`: :class:`BatchSimulation`, many vehicles on ``mujoco.batch``;
- :mod:`~huauv_mj.sim.batch_parts`: the batch's engine: its parts (each a mujoco.batch),
  their frozen plan and the law groups;
- :mod:`~huauv_mj.sim.sensing`: the measured state and its seeded noise;
- :mod:`~huauv_mj.sim.contact_gate`: contacts only near the seabed;
- :mod:`~huauv_mj.sim.profile`: where a batch's CPU time goes;
- :mod:`~huauv_mj.sim.log`: the log's schema and its ``.npz`` file.
"""
