<!--
  huauv-mj: the two-layer hybrid aerial-underwater octorotor of Khatri et al. (2023).

  Every physical number is explained in models/octorotor/README.md (the model card), and all of them
  equal huauv_mj/core/params.py:VehicleParams; tests/test_model.py checks that the two agree.

  Frames: world z up, the water surface is z = 0. The body frame is centred on the CoM.
  Rotors 1-4 (aerial, top layer, z = +0.08) and 5-8 (screw, bottom layer, z = -0.08) sit in an
  X at l = 0.27 m, i.e. at (+-0.19091883, +-0.19091883): 1 front-left, 2 rear-left,
  3 rear-right, 4 front-right, screw 4+i under rotor i.

  Each rotor is a site motor: ctrl is its thrust in newtons along the site's +z axis, and the
  sixth gear entry is the reaction yaw torque per newton (d/b = 7.5e-7/3.13e-5 = 0.023961661 m
  for the aerial layer, d_w/b_w = 6.1e-5/2.55e-3 = 0.023921569 m for the screws). Its sign
  gives the spin sense so that eqs. 4-A/4-B hold:
    aerial yaw = d (w1^2 - w2^2 + w3^2 - w4^2),  screw yaw = d_w (-w5^2 + w6^2 - w7^2 + w8^2).
  ctrlrange is b * omega_max^2: 3.13e-5 * 500^2 = 7.825 N (aerial rotors only push);
  2.55e-3 * 50^2 = 6.375 N either way for the bidirectional screws.

  Fluid forces (buoyancy, drag, density blend, gyroscopic effect, rotor medium effectiveness,
  the matched uncertainty) are not MuJoCo's: the huauv.fluid engine plugin declared below adds
  them (huauv_mj/physics/native/hydro_*.c; load it first with huauv_mj.physics.hydro.load_plugin()). Its
  attributes are the paper's model ("blend" immersion: eq. 5 at the CoM); they equal
  huauv_mj.physics.model.fluid_config(VehicleParams()), which tests/test_model.py checks.
-->
<mujoco model="huauv">
  <compiler angle="radian" autolimits="true"/>

  <!-- No built-in fluid: density and viscosity stay 0; the huauv.fluid plugin adds the forces. -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81" density="0" viscosity="0"/>

  <extension>
    <plugin plugin="huauv.fluid">
      <instance name="huauv">
        <!-- Table 1: V, D_P, D_zeta, d_e, rho_a, rho_w; docs/paper-reading.md: r_c, rotor coefficients -->
        <config key="immersion" value="blend"/>
        <config key="terms" value="buoyancy linear_drag angular_drag gyroscopic medium disturbance"/>
        <config key="volume" value="0.0013427"/>
        <config key="cob" value="0 0 0.02"/>
        <config key="blend_width" value="0.1"/>
        <config key="rho_air" value="1.24"/>
        <config key="rho_water" value="1000"/>
        <config key="drag_water" value="0.016321 0.016321 0.02568"/>
        <config key="drag_air" value="0.016321 0.016321 0.02568"/>
        <config key="angular_drag_water" value="0.004738 0.004738 0.009477"/>
        <config key="angular_drag_air" value="0.004738 0.004738 0.009477"/>
        <!-- the matched uncertainty Lambda(t): bias, amplitude, frequency, scale, phase (model card) -->
        <config key="disturbance" value="0.02 0.2 1 1 0"/>
        <config key="rotors" value="rotor1 rotor2 rotor3 rotor4 screw5 screw6 screw7 screw8"/>
        <config key="rotor_air" value="1 1 1 1 0 0 0 0"/>
        <config key="rotor_water" value="0 0 0 0 1 1 1 1"/>
        <config key="rotor_blend" value="0.05"/>
        <config key="rotor_inertia" value="4.439e-5 4.439e-5 4.439e-5 4.439e-5 1e-5 1e-5 1e-5 1e-5"/>
        <config key="rotor_thrust_coef" value="3.13e-5 3.13e-5 3.13e-5 3.13e-5 2.55e-3 2.55e-3 2.55e-3 2.55e-3"/>
      </instance>
    </plugin>
  </extension>

  <default>
    <default class="huauv">
      <geom mass="0"/>
      <site group="5" size="0.01"/>
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0"/>
      </default>
      <default class="collision">
        <geom group="3" type="box" rgba="0.8 0.2 0.2 0.3"/>
      </default>
      <default class="fluid">
        <geom group="4" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.6 0.9 0.3"/>
      </default>
      <default class="aerial_thrust">
        <motor ctrlrange="0 7.825"/>
      </default>
      <default class="screw_thrust">
        <motor ctrlrange="-6.375 6.375"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="hull" rgba="0.92 0.55 0.12 1"/>
    <material name="arm" rgba="0.15 0.15 0.17 1"/>
    <material name="aerial_blade" rgba="0.85 0.85 0.9 0.55"/>
    <material name="screw_blade" rgba="0.2 0.45 0.85 0.8"/>
  </asset>

  <worldbody>
    <body name="huauv" pos="0 0 2" childclass="huauv">
      <freejoint name="root"/>
      <plugin instance="huauv"/>
      <!--
        Table 1: m = 1.5 kg, I = diag[144648.98, 144648.61, 154104.84] x 1e-7 kg m^2.
        The inertial frame is the body frame (CoM at the origin, principal axes = body axes).
      -->
      <inertial pos="0 0 0" mass="1.5" diaginertia="0.014464898 0.014464861 0.015410484"/>

      <camera name="track" mode="trackcom" pos="-3.2 -3.2 1.6" xyaxes="0.7071 -0.7071 0 0.2425 0.2425 0.9397" fovy="50"/>
      <camera name="chase" mode="track" pos="-2.5 0 0.8" xyaxes="0 -1 0 0.3 0 1" fovy="55"/>
      <camera name="fpv" pos="0.12 0 0" xyaxes="0 -1 0 0 0 1" fovy="90"/>

      <!-- d_e = 0.02 m: the centre of buoyancy lies above the CoM (Table 1). -->
      <site name="cob" pos="0 0 0.02"/>
      <site name="imu" pos="0 0 0"/>

      <geom name="hull_visual" class="visual" type="cylinder" size="0.07 0.05" material="hull"/>
      <geom name="dome_visual" class="visual" type="sphere" size="0.06" pos="0 0 0.04" material="hull"/>
      <geom name="arm1_visual" class="visual" type="capsule" size="0.012" fromto="0 0 0 0.19091883 0.19091883 0" material="arm"/>
      <geom name="arm2_visual" class="visual" type="capsule" size="0.012" fromto="0 0 0 -0.19091883 0.19091883 0" material="arm"/>
      <geom name="arm3_visual" class="visual" type="capsule" size="0.012" fromto="0 0 0 -0.19091883 -0.19091883 0" material="arm"/>
      <geom name="arm4_visual" class="visual" type="capsule" size="0.012" fromto="0 0 0 0.19091883 -0.19091883 0" material="arm"/>
      <geom name="mast1_visual" class="visual" type="capsule" size="0.008" fromto="0.19091883 0.19091883 -0.08 0.19091883 0.19091883 0.08" material="arm"/>
      <geom name="mast2_visual" class="visual" type="capsule" size="0.008" fromto="-0.19091883 0.19091883 -0.08 -0.19091883 0.19091883 0.08" material="arm"/>
      <geom name="mast3_visual" class="visual" type="capsule" size="0.008" fromto="-0.19091883 -0.19091883 -0.08 -0.19091883 -0.19091883 0.08" material="arm"/>
      <geom name="mast4_visual" class="visual" type="capsule" size="0.008" fromto="0.19091883 -0.19091883 -0.08 0.19091883 -0.19091883 0.08" material="arm"/>

      <geom name="rotor1_visual" class="visual" type="cylinder" size="0.11 0.003" pos="0.19091883 0.19091883 0.08" material="aerial_blade"/>
      <geom name="rotor2_visual" class="visual" type="cylinder" size="0.11 0.003" pos="-0.19091883 0.19091883 0.08" material="aerial_blade"/>
      <geom name="rotor3_visual" class="visual" type="cylinder" size="0.11 0.003" pos="-0.19091883 -0.19091883 0.08" material="aerial_blade"/>
      <geom name="rotor4_visual" class="visual" type="cylinder" size="0.11 0.003" pos="0.19091883 -0.19091883 0.08" material="aerial_blade"/>
      <geom name="screw5_visual" class="visual" type="cylinder" size="0.075 0.012" pos="0.19091883 0.19091883 -0.08" material="screw_blade"/>
      <geom name="screw6_visual" class="visual" type="cylinder" size="0.075 0.012" pos="-0.19091883 0.19091883 -0.08" material="screw_blade"/>
      <geom name="screw7_visual" class="visual" type="cylinder" size="0.075 0.012" pos="-0.19091883 -0.19091883 -0.08" material="screw_blade"/>
      <geom name="screw8_visual" class="visual" type="cylinder" size="0.075 0.012" pos="0.19091883 -0.19091883 -0.08" material="screw_blade"/>

      <!-- Collision: the hull and the two rotor layers as flat boxes (massless). -->
      <geom name="hull_collision" class="collision" size="0.07 0.07 0.06"/>
      <geom name="top_collision" class="collision" size="0.30 0.30 0.01" pos="0 0 0.08"/>
      <geom name="bottom_collision" class="collision" size="0.27 0.27 0.015" pos="0 0 -0.08"/>

      <!--
        Fluid (class fluid, group 4, no contacts): what geometric immersion displaces, shaped
        after the vehicle and solved so that, submerged, it is Table 1's V and d_e (the model
        card derives each number; huauv_mj.physics.fluid_body solves the hull's half-height
        and height).
      -->
      <geom name="hull_fluid" class="fluid" size="0.07 0.0220508858193" pos="0 0 0.0241782085042"/>
      <geom name="dome_fluid" class="fluid" size="0.05 0.01" pos="0 0 0.0562290943235"/>
      <geom name="arm1_fluid" class="fluid" size="0.008" fromto="0.04949747 0.04949747 0 0.18101934 0.18101934 0"/>
      <geom name="arm2_fluid" class="fluid" size="0.008" fromto="-0.04949747 0.04949747 0 -0.18101934 0.18101934 0"/>
      <geom name="arm3_fluid" class="fluid" size="0.008" fromto="-0.04949747 -0.04949747 0 -0.18101934 -0.18101934 0"/>
      <geom name="arm4_fluid" class="fluid" size="0.008" fromto="0.04949747 -0.04949747 0 0.18101934 -0.18101934 0"/>
      <geom name="mast1_fluid" class="fluid" size="0.014 0.0725" pos="0.19091883 0.19091883 0.0045"/>
      <geom name="mast2_fluid" class="fluid" size="0.014 0.0725" pos="-0.19091883 0.19091883 0.0045"/>
      <geom name="mast3_fluid" class="fluid" size="0.014 0.0725" pos="-0.19091883 -0.19091883 0.0045"/>
      <geom name="mast4_fluid" class="fluid" size="0.014 0.0725" pos="0.19091883 -0.19091883 0.0045"/>

      <!-- Rotor discs: a site's size is its disc's radius, as its visual blade's (the fluid's rotor_radius). -->
      <site name="rotor1" size="0.11" pos="0.19091883 0.19091883 0.08"/>
      <site name="rotor2" size="0.11" pos="-0.19091883 0.19091883 0.08"/>
      <site name="rotor3" size="0.11" pos="-0.19091883 -0.19091883 0.08"/>
      <site name="rotor4" size="0.11" pos="0.19091883 -0.19091883 0.08"/>
      <site name="screw5" size="0.075" pos="0.19091883 0.19091883 -0.08"/>
      <site name="screw6" size="0.075" pos="-0.19091883 0.19091883 -0.08"/>
      <site name="screw7" size="0.075" pos="-0.19091883 -0.19091883 -0.08"/>
      <site name="screw8" size="0.075" pos="0.19091883 -0.19091883 -0.08"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="rotor1" class="aerial_thrust" site="rotor1" gear="0 0 1 0 0 0.023961661"/>
    <motor name="rotor2" class="aerial_thrust" site="rotor2" gear="0 0 1 0 0 -0.023961661"/>
    <motor name="rotor3" class="aerial_thrust" site="rotor3" gear="0 0 1 0 0 0.023961661"/>
    <motor name="rotor4" class="aerial_thrust" site="rotor4" gear="0 0 1 0 0 -0.023961661"/>
    <motor name="screw5" class="screw_thrust" site="screw5" gear="0 0 1 0 0 -0.023921569"/>
    <motor name="screw6" class="screw_thrust" site="screw6" gear="0 0 1 0 0 0.023921569"/>
    <motor name="screw7" class="screw_thrust" site="screw7" gear="0 0 1 0 0 -0.023921569"/>
    <motor name="screw8" class="screw_thrust" site="screw8" gear="0 0 1 0 0 0.023921569"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <framepos name="imu_pos" objtype="site" objname="imu"/>
  </sensor>

  <keyframe>
    <!--
      hover (air, z = 2 m): thrust balances weight less the air's buoyancy,
        (m - rho_a V) g = (1.5 - 1.24 * 1.3427e-3) * 9.81 = 14.698667 N, i.e. 3.6746667 N per
        aerial rotor (omega = sqrt(3.6746667 / 3.13e-5) = 342.6 rad/s, 69 % of omega_max).
      hover_water (z = -2 m): the vehicle is negatively buoyant,
        (m - rho_w V) g = (1.5 - 1000 * 1.3427e-3) * 9.81 = 1.5431130 N, i.e. 0.38577825 N per
        screw (omega = sqrt(0.38577825 / 2.55e-3) = 12.3 rad/s).
    -->
    <key name="hover" qpos="0 0 2 1 0 0 0" ctrl="3.6746667 3.6746667 3.6746667 3.6746667 0 0 0 0"/>
    <key name="hover_water" qpos="0 0 -2 1 0 0 0" ctrl="0 0 0 0 0.38577825 0.38577825 0.38577825 0.38577825"/>
  </keyframe>
</mujoco>
