<!-- A quadrotor built the way published drone models are (see README.md): visual meshes in
     group 2 that collide with nothing, propellers as massless bodies welded to the airframe,
     one bounding collision sphere, and the airframe's mass and inertia given by hand. -->
<mujoco model="corpus_drone">
  <compiler angle="degree" meshdir="assets" autolimits="true"/>
  <option timestep="0.004"/>

  <default>
    <default class="drone">
      <default class="visual">
        <geom type="mesh" group="2" contype="0" conaffinity="0" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" type="sphere" rgba="0 0 0 0"/>
      </default>
      <site group="5"/>
    </default>
  </default>

  <asset>
    <mesh file="canopy.obj"/>
    <mesh file="arm.obj"/>
    <mesh file="motor.obj"/>
    <mesh file="prop.obj"/>
  </asset>

  <worldbody>
    <body name="drone" pos="0 0 0.5" childclass="drone">
      <freejoint/>
      <inertial pos="0 0 -0.015" mass="2.3" diaginertia="0.030 0.030 0.052"/>
      <geom name="bound" class="collision" size="0.41"/>
      <geom class="visual" mesh="canopy" rgba="0.2 0.2 0.25 1"/>
      <geom class="visual" mesh="arm" pos="0.1 0.1 0" euler="0 0 45"/>
      <geom class="visual" mesh="arm" pos="-0.1 0.1 0" euler="0 0 135"/>
      <geom class="visual" mesh="arm" pos="-0.1 -0.1 0" euler="0 0 225"/>
      <geom class="visual" mesh="arm" pos="0.1 -0.1 0" euler="0 0 315"/>
      <geom class="visual" mesh="motor" pos="0.19 0.19 0.02"/>
      <geom class="visual" mesh="motor" pos="-0.19 0.19 0.02"/>
      <geom class="visual" mesh="motor" pos="-0.19 -0.19 0.02"/>
      <geom class="visual" mesh="motor" pos="0.19 -0.19 0.02"/>
      <body name="prop_fl" pos="0.19 0.19 0.045">
        <geom class="visual" mesh="prop" rgba="0.8 0.8 0.8 1"/>
        <site name="rotor_fl" size="0.12"/>
      </body>
      <body name="prop_bl" pos="-0.19 0.19 0.045" euler="0 0 60">
        <geom class="visual" mesh="prop" rgba="0.8 0.8 0.8 1"/>
        <site name="rotor_bl" size="0.12"/>
      </body>
      <body name="prop_br" pos="-0.19 -0.19 0.045" euler="0 0 120">
        <geom class="visual" mesh="prop" rgba="0.8 0.8 0.8 1"/>
        <site name="rotor_br" size="0.12"/>
      </body>
      <body name="prop_fr" pos="0.19 -0.19 0.045" euler="0 0 30">
        <geom class="visual" mesh="prop" rgba="0.8 0.8 0.8 1"/>
        <site name="rotor_fr" size="0.12"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor class="drone" name="fl" site="rotor_fl" gear="0 0 1 0 0 -0.0201" ctrlrange="0 13"/>
    <motor class="drone" name="bl" site="rotor_bl" gear="0 0 1 0 0 0.0201" ctrlrange="0 13"/>
    <motor class="drone" name="br" site="rotor_br" gear="0 0 1 0 0 -0.0201" ctrlrange="0 13"/>
    <motor class="drone" name="fr" site="rotor_fr" gear="0 0 1 0 0 0.0201" ctrlrange="0 13"/>
  </actuator>
</mujoco>
