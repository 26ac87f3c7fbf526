"""Simulation: one vehicle or many, under a controller at its rate.

- :mod:`~huauv_mj.sim.simulation`: :class:`Simulation`, one vehicle with its fluid;
- :mod:`~huauv_mj.sim.run_loops`: the stepping loops behind ``Simulation.run`` and their rows;
- :mod:`~huauv_mj.sim.control_loop`: :class:`ControlLoop`, the controller at its rate;
- :mod:`~huauv_mj.sim.control_update`: the control loop's update, compiled or in Python;
- :mod:`~huauv_mj.sim.batch`: :class:`BatchSimulation`, many vehicles on ``mujoco.batch``;
- :mod:`~huauv_mj.sim.batch_parts`: the batch's parts (each a mujoco.batch) and law groups;
- :mod:`~huauv_mj.sim.sensing`: the measured state and its seeded noise;
- :mod:`~huauv_mj.sim.contact_gate`: contacts only near the seabed;
- :mod:`~huauv_mj.sim.log`: the log's schema and its ``.npz`` file.
"""
