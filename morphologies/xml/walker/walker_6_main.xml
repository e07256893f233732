<mujoco model="walker_6_main">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true" />
  <option timestep="0.002" integrator="RK4" />
  <custom>
    <text name="amorph_family" data="walker" />
    <numeric name="amorph_healthy_z" data="0.8 2" />
  </custom>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1=".2 .3 .4" rgb2=".1 .15 .2" />
    <material name="grid" texture="grid" texrepeat="20 20" reflectance=".1" />
  </asset>
  <default>
    <joint damping="0.1" armature="0.01" />
    <geom density="1000" friction="0.9 0.1 0.1" contype="1" conaffinity="0" condim="3" />
    <motor ctrlrange="-1 1" />
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="50 50 0.1" material="grid" contype="1" conaffinity="1" friction="0.7 0.1 0.1" condim="3" />
    <body name="torso" pos="0 0 1.6">
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.6" limited="false" stiffness="0" damping="0" armature="0" />
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.6" ref="1.25" limited="false" stiffness="0" damping="0" armature="0" />
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 -0.35" limited="false" stiffness="0" damping="0" armature="0" />
      <geom name="torso" type="capsule" size="0.07" fromto="0 0 0 0 0 -0.6" />
      <body name="left1" pos="0 0 -0.6">
        <joint name="left1_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-75 75" />
        <geom name="left1" type="capsule" size="0.056" fromto="0 0 0 0 0 -0.48" />
        <body name="left2" pos="0 0 -0.48">
          <joint name="left2_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-75 75" />
          <geom name="left2" type="capsule" size="0.0448" fromto="0 0 0 0 0 -0.384" />
          <body name="left3" pos="0 0 -0.384">
            <joint name="left3_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-75 75" />
            <geom name="left3" type="capsule" size="0.06" fromto="0 0 0 0.2 0 0" />
          </body>
        </body>
      </body>
      <body name="right1" pos="0 0 -0.6">
        <joint name="right1_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-75 75" />
        <geom name="right1" type="capsule" size="0.056" fromto="0 0 0 0 0 -0.48" />
        <body name="right2" pos="0 0 -0.48">
          <joint name="right2_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-75 75" />
          <geom name="right2" type="capsule" size="0.0448" fromto="0 0 0 0 0 -0.384" />
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="left1_joint" joint="left1_joint" gear="100" />
    <motor name="left2_joint" joint="left2_joint" gear="100" />
    <motor name="left3_joint" joint="left3_joint" gear="100" />
    <motor name="right1_joint" joint="right1_joint" gear="100" />
    <motor name="right2_joint" joint="right2_joint" gear="100" />
  </actuator>
</mujoco>
