<!--
  The quadrotor over still water (z = 0) and a seabed at z = -10 m, as models/scene.xml for
  the octorotor; the surface is visual only: the fluid is the vehicle's huauv.fluid plugin.
-->
<mujoco model="quadrotor scene">
  <include file="quadrotor.xml"/>

  <statistic center="0 0 0" extent="6" meansize="0.1"/>

  <visual>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.35 0.35 0.35" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="135" elevation="-15" offwidth="1920" offheight="1080"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.45 0.65 0.9" rgb2="0.05 0.1 0.2" width="512" height="3072"/>
    <texture name="sand" type="2d" builtin="checker" rgb1="0.55 0.5 0.38" rgb2="0.48 0.43 0.32" width="300" height="300" mark="edge" markrgb="0.4 0.36 0.27"/>
    <material name="seabed" texture="sand" texuniform="true" texrepeat="4 4" reflectance="0.05"/>
    <material name="water" rgba="0.1 0.45 0.75 0.35" reflectance="0.2" specular="0.6" shininess="0.8"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 12" dir="0 0 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <camera name="side" pos="0 -9 0.5" xyaxes="1 0 0 0 0.1 1" fovy="45"/>
    <geom name="seabed" type="plane" size="60 60 0.1" pos="0 0 -10" material="seabed"/>
    <geom name="water_surface" type="box" size="60 60 0.002" pos="0 0 0" material="water" contype="0" conaffinity="0" group="1"/>
  </worldbody>
</mujoco>
