<!--
  huauv-mj: a hybrid aerial-underwater quadrotor whose four propellers work in both media.

  Every number is derived in models/quadrotor/README.md (the model card) and equals
  huauv_mj.core.vehicles.QUADROTOR; tests/test_quadrotor.py checks that the two agree.

  Frames: world z up, the water surface is z = 0; the body frame is centred on the CoM.
  Propellers 1-4 sit 5 cm above the CoM at (+-0.2, +-0.2): 1 front-left, 2 rear-left,
  3 rear-right, 4 front-right, spinning as the paper's aerial layer (eq. 4-A).

  Each propeller is a site motor whose ctrl is a throttle in [-1, 1] (a reversible speed
  controller). The huauv.fluid plugin turns it into thrust by the medium the disc is in:
  b_a omega_a,max^2 = 3.13e-5 * 500^2 = 7.825 N per unit in air, b_w omega_w,max^2 =
  2.55e-3 * 50^2 = 6.375 N per unit in water (the paper's aerial and screw coefficients).
  The sixth gear entry is the reaction yaw torque per newton, d/b = 0.023961661 m.

  Geometric immersion: the fluid geoms (class fluid, group 4: the collision shapes, hull, arms
  and motor pods, 1.1247 L, none overlapping, the hull's half-height and height solved for V
  and the centre of buoyancy) are what displaces water, so the vehicle sinks slowly (weight
  11.772 N, buoyancy 11.033 N).
-->
<mujoco model="quadrotor">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81" density="0" viscosity="0"/>

  <extension>
    <plugin plugin="huauv.fluid">
      <instance name="quadrotor">
        <config key="immersion" value="geometric"/>
        <config key="geoms" value="group:4"/>
        <!-- the stated drag per body axis: C_d A and the strip estimate of the collision geoms -->
        <config key="drag_water" value="0.024626 0.024626 0.027005"/>
        <config key="drag_air" value="0.024626 0.024626 0.027005"/>
        <config key="angular_drag_water" value="4.929e-4 4.929e-4 1.807e-4"/>
        <config key="angular_drag_air" value="4.929e-4 4.929e-4 1.807e-4"/>
        <config key="rho_air" value="1.24"/>
        <config key="rho_water" value="1000"/>
        <config key="rotors" value="prop1 prop2 prop3 prop4"/>
        <config key="rotor_air" value="7.825"/>
        <config key="rotor_water" value="6.375"/>
        <config key="rotor_blend" value="0.05"/>
        <config key="disturbance" value="0.02 0.2 1 1 0"/>
      </instance>
    </plugin>
  </extension>

  <default>
    <default class="quadrotor">
      <geom mass="0"/>
      <site group="5" size="0.01"/>
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0"/>
      </default>
      <default class="collision">
        <geom group="3" rgba="0.8 0.2 0.2 0.3"/>
      </default>
      <default class="fluid">
        <geom group="4" contype="0" conaffinity="0" rgba="0.2 0.6 0.9 0.3"/>
      </default>
      <default class="propeller">
        <motor ctrlrange="-1 1"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="hull" rgba="0.15 0.55 0.75 1"/>
    <material name="arm" rgba="0.15 0.15 0.17 1"/>
    <material name="blade" rgba="0.85 0.85 0.9 0.55"/>
  </asset>

  <worldbody>
    <body name="quadrotor" pos="0 0 2" childclass="quadrotor">
      <freejoint name="root"/>
      <plugin instance="quadrotor"/>
      <!-- 1.2 kg; the inertia of the mass budget in the model card, about its CoM -->
      <inertial pos="0 0 0" mass="1.2" diaginertia="0.01387505 0.01387505 0.02627058"/>

      <camera name="track" mode="trackcom" pos="-2.4 -2.4 1.2" xyaxes="0.7071 -0.7071 0 0.2425 0.2425 0.9397" fovy="50"/>
      <site name="imu" pos="0 0 0"/>

      <geom name="hull_collision" class="collision" type="cylinder" size="0.055 0.0393"/>
      <geom name="arm1_collision" class="collision" type="box" size="0.10492 0.008 0.008" pos="0.11308 0.11308 0" euler="0 0 0.785398163"/>
      <geom name="arm2_collision" class="collision" type="box" size="0.10492 0.008 0.008" pos="-0.11308 0.11308 0" euler="0 0 2.356194490"/>
      <geom name="arm3_collision" class="collision" type="box" size="0.10492 0.008 0.008" pos="-0.11308 -0.11308 0" euler="0 0 -2.356194490"/>
      <geom name="arm4_collision" class="collision" type="box" size="0.10492 0.008 0.008" pos="0.11308 -0.11308 0" euler="0 0 -0.785398163"/>
      <geom name="pod1_collision" class="collision" type="cylinder" size="0.018 0.02" pos="0.2 0.2 0.02"/>
      <geom name="pod2_collision" class="collision" type="cylinder" size="0.018 0.02" pos="-0.2 0.2 0.02"/>
      <geom name="pod3_collision" class="collision" type="cylinder" size="0.018 0.02" pos="-0.2 -0.2 0.02"/>
      <geom name="pod4_collision" class="collision" type="cylinder" size="0.018 0.02" pos="0.2 -0.2 0.02"/>
      <!-- Fluid (class fluid, group 4, no contacts): the collision shapes, the hull's
           half-height and height solved for V and the centre of buoyancy (model card) -->
      <geom name="hull_fluid" class="fluid" type="cylinder" size="0.055 0.0392999999998" pos="0 0 -1.26704412387e-14"/>
      <geom name="arm1_fluid" class="fluid" type="box" size="0.10492 0.008 0.008" pos="0.11308 0.11308 0" euler="0 0 0.785398163"/>
      <geom name="arm2_fluid" class="fluid" type="box" size="0.10492 0.008 0.008" pos="-0.11308 0.11308 0" euler="0 0 2.356194490"/>
      <geom name="arm3_fluid" class="fluid" type="box" size="0.10492 0.008 0.008" pos="-0.11308 -0.11308 0" euler="0 0 -2.356194490"/>
      <geom name="arm4_fluid" class="fluid" type="box" size="0.10492 0.008 0.008" pos="0.11308 -0.11308 0" euler="0 0 -0.785398163"/>
      <geom name="pod1_fluid" class="fluid" type="cylinder" size="0.018 0.02" pos="0.2 0.2 0.02"/>
      <geom name="pod2_fluid" class="fluid" type="cylinder" size="0.018 0.02" pos="-0.2 0.2 0.02"/>
      <geom name="pod3_fluid" class="fluid" type="cylinder" size="0.018 0.02" pos="-0.2 -0.2 0.02"/>
      <geom name="pod4_fluid" class="fluid" type="cylinder" size="0.018 0.02" pos="0.2 -0.2 0.02"/>

      <geom name="hull_visual" class="visual" type="cylinder" size="0.055 0.0393" material="hull"/>
      <geom name="dome_visual" class="visual" type="sphere" size="0.045" pos="0 0 0.02" material="hull"/>
      <geom name="arm1_visual" class="visual" type="box" size="0.10492 0.008 0.008" pos="0.11308 0.11308 0" euler="0 0 0.785398163" material="arm"/>
      <geom name="arm2_visual" class="visual" type="box" size="0.10492 0.008 0.008" pos="-0.11308 0.11308 0" euler="0 0 2.356194490" material="arm"/>
      <geom name="arm3_visual" class="visual" type="box" size="0.10492 0.008 0.008" pos="-0.11308 -0.11308 0" euler="0 0 -2.356194490" material="arm"/>
      <geom name="arm4_visual" class="visual" type="box" size="0.10492 0.008 0.008" pos="0.11308 -0.11308 0" euler="0 0 -0.785398163" material="arm"/>
      <geom name="pod1_visual" class="visual" type="cylinder" size="0.018 0.02" pos="0.2 0.2 0.02" material="arm"/>
      <geom name="pod2_visual" class="visual" type="cylinder" size="0.018 0.02" pos="-0.2 0.2 0.02" material="arm"/>
      <geom name="pod3_visual" class="visual" type="cylinder" size="0.018 0.02" pos="-0.2 -0.2 0.02" material="arm"/>
      <geom name="pod4_visual" class="visual" type="cylinder" size="0.018 0.02" pos="0.2 -0.2 0.02" material="arm"/>
      <geom name="prop1_visual" class="visual" type="cylinder" size="0.12 0.003" pos="0.2 0.2 0.05" material="blade"/>
      <geom name="prop2_visual" class="visual" type="cylinder" size="0.12 0.003" pos="-0.2 0.2 0.05" material="blade"/>
      <geom name="prop3_visual" class="visual" type="cylinder" size="0.12 0.003" pos="-0.2 -0.2 0.05" material="blade"/>
      <geom name="prop4_visual" class="visual" type="cylinder" size="0.12 0.003" pos="0.2 -0.2 0.05" material="blade"/>

      <!-- Rotor discs: a site's size is its disc's radius, as its visual blade's (the fluid's rotor_radius). -->
      <site name="prop1" size="0.12" pos="0.2 0.2 0.05"/>
      <site name="prop2" size="0.12" pos="-0.2 0.2 0.05"/>
      <site name="prop3" size="0.12" pos="-0.2 -0.2 0.05"/>
      <site name="prop4" size="0.12" pos="0.2 -0.2 0.05"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="prop1" class="propeller" site="prop1" gear="0 0 1 0 0 0.023961661"/>
    <motor name="prop2" class="propeller" site="prop2" gear="0 0 1 0 0 -0.023961661"/>
    <motor name="prop3" class="propeller" site="prop3" gear="0 0 1 0 0 0.023961661"/>
    <motor name="prop4" class="propeller" site="prop4" gear="0 0 1 0 0 -0.023961661"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
  </sensor>

  <keyframe>
    <!-- hover in air at 2 m: (m - rho_a V) g / 4 / 7.825 N = 0.3756651 throttle per propeller;
         at -2 m, (m - rho_w V) g / 4 / 6.375 N = 0.02896947 -->
    <key name="hover" qpos="0 0 2 1 0 0 0" ctrl="0.3756651 0.3756651 0.3756651 0.3756651"/>
    <key name="hover_water" qpos="0 0 -2 1 0 0 0" ctrl="0.02896947 0.02896947 0.02896947 0.02896947"/>
  </keyframe>
</mujoco>
