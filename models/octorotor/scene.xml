<!--
  The huauv scene: the vehicle over a water surface at z = 0 and a seabed at z = -10 m
  (the deepest scenario set point is -3 m): models/common/ocean.xml, shared with the other vehicles'
  scenes. The surface is visual only: the fluid forces come from the huauv.fluid plugin.
-->
<mujoco model="huauv scene">
  <include file="octorotor.xml"/>

  <compiler texturedir="../common/assets"/>
  <include file="../common/ocean.xml"/>

  <worldbody>
    <camera name="side" pos="0 -9 0.5" xyaxes="1 0 0 0 0.1 1" fovy="45"/>
    <camera name="surface_wide" pos="6 -6 3" xyaxes="0.7071 0.7071 0 -0.2 0.2 0.96" fovy="50"/>
  </worldbody>
</mujoco>
