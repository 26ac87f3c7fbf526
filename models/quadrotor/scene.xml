<!--
  The quadrotor in models/common/ocean.xml (still water at z = 0, a seabed at z = -10 m), as
  models/octorotor/scene.xml for the octorotor; the surface is visual only: the fluid is the vehicle's huauv.fluid plugin.
-->
<mujoco model="quadrotor scene">
  <include file="quadrotor.xml"/>

  <compiler texturedir="../common/assets"/>
  <include file="../common/ocean.xml"/>

  <worldbody>
    <camera name="side" pos="0 -9 0.5" xyaxes="1 0 0 0 0.1 1" fovy="45"/>
  </worldbody>
</mujoco>
