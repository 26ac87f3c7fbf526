<!--
  The world every huauv scene shares: sky, sea surface, seabed, sun and the visual settings.
  Visual only: the surface and the water's forces are the huauv.fluid plugin's (still water at
  z = 0 unless the plugin is given waves); nothing here touches the physics but the seabed,
  a solid plane at z = -10 m (the deepest scenario set point is -3 m).

  * The sky is a gradient skybox; `haze` fades the seabed plane and the surface into it at
    the horizon.
  * The seabed is a plane (drawn to the horizon) with a procedural sand texture
    (scripts/make_textures.py).
  * The sea surface is a height field, 200 m x 200 m at 1 m spacing, translucent, with a
    procedural water texture (a 5 m tile): flat at z = 0 as compiled; a renderer draws the waves by writing the plugin's
    surface eta(x, y, t) into it (huauv_mj.pictures.scenery.Surface). Its flat base is 1 mm thick.
  * Fog here is the fog of air, in the sky's colour at the horizon, from 5 x extent = 30 m to
    100 m, where the surface's edge fades into the sky; huauv_mj.pictures.scenery swaps in the
    water's fog while the camera is below the surface.
  Texture files are found through the including scene's compiler texturedir.
-->
<mujoco model="ocean">
  <statistic center="0 0 0" extent="6" meansize="0.1"/>

  <visual>
    <headlight diffuse="0.45 0.45 0.45" ambient="0.3 0.3 0.32" specular="0.1 0.1 0.1"/>
    <rgba haze="0.62 0.76 0.9 1" fog="0.62 0.76 0.9 1"/>
    <map fogstart="5" fogend="16.7" haze="0.4" znear="0.01" zfar="60"/>
    <global azimuth="135" elevation="-15" offwidth="1920" offheight="1080"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.62 0.76 0.9" rgb2="0.12 0.3 0.6" width="256" height="1536"/>
    <texture name="sand" type="2d" file="seabed.png"/>
    <texture name="ripples" type="2d" file="water.png"/>
    <material name="seabed" texture="sand" texuniform="true" texrepeat="0.5 0.5" specular="0.05" shininess="0.1"/>
    <material name="water" texture="ripples" texrepeat="40 40" rgba="0.6 0.85 1 0.42" specular="0.9" shininess="0.9"/>
    <hfield name="sea" nrow="201" ncol="201" size="100 100 0.01 0.001"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 30" dir="0.3 0.2 -1" directional="true" diffuse="0.75 0.73 0.68" castshadow="true"/>
    <geom name="seabed" type="plane" size="0 0 0.1" pos="0 0 -10" material="seabed"/>
    <geom name="water_surface" type="hfield" hfield="sea" material="water" contype="0" conaffinity="0" group="1"/>
  </worldbody>
</mujoco>
