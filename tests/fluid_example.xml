<!-- The model docs/fluid.md's example stands for ("any_model.xml"): a free box, and a free
     torso with a hinged limb. Written for the docs' tests. -->
<mujoco model="fluid_example">
  <worldbody>
    <body name="box" pos="0 0 -0.5">
      <freejoint/>
      <geom type="box" size="0.2 0.1 0.05" density="500"/>
    </body>
    <body name="torso" pos="1 0 -0.5">
      <freejoint/>
      <geom type="capsule" size="0.05 0.2" euler="0 90 0" density="800"/>
      <body name="limb" pos="0.25 0 0">
        <joint type="hinge" axis="0 1 0"/>
        <geom type="capsule" size="0.03 0.1" fromto="0 0 0 0.2 0 0" density="800"/>
      </body>
    </body>
  </worldbody>
</mujoco>
