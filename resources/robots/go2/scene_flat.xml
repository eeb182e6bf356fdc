<!-- Go2 on a flat plane: for the viewer and tests.  Training scenes are built in code from go2.xml. -->
<mujoco model="go2_scene_flat">
  <include file="go2.xml"/>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <!-- default contype=1 conaffinity=1: collides with the robot (contype=1, conaffinity=0) -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid"/>
  </worldbody>
</mujoco>
