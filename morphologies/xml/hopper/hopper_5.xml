<mujoco model="hopper_5">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true" />
  <option timestep="0.002" integrator="RK4" />
  <custom>
    <text name="amorph_family" data="hopper" />
    <numeric name="amorph_healthy_z" data="0.95" />
  </custom>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1=".2 .3 .4" rgb2=".1 .15 .2" />
    <material name="grid" texture="grid" texrepeat="20 20" reflectance=".1" />
  </asset>
  <default>
    <joint damping="1" armature="1" />
    <geom density="1000" friction="0.9 0.005 0.0001" contype="1" conaffinity="1" condim="1" margin="0.001" />
    <motor ctrlrange="-1 1" />
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="50 50 0.1" material="grid" contype="1" conaffinity="1" friction="1 0.005 0.0001" condim="3" />
    <body name="torso" pos="0 0 1.75">
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.75" limited="false" stiffness="0" damping="0" armature="0" />
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.75" ref="1.75" limited="false" stiffness="0" damping="0" armature="0" />
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0" limited="false" stiffness="0" damping="0" armature="0" />
      <geom name="torso" type="capsule" size="0.05" fromto="0 0 0.2 0 0 -0.2" />
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0" />
        <geom name="thigh" type="capsule" size="0.05" fromto="0 0 0 0 0 -0.45" />
        <body name="leg" pos="0 0 -0.7">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0" />
          <geom name="leg" type="capsule" size="0.04" fromto="0 0 0.25 0 0 -0.25" />
          <body name="lower_leg" pos="0 0 -0.5">
            <joint name="lower_leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0" />
            <geom name="lower_leg" type="capsule" size="0.04" fromto="0 0 0.25 0 0 -0.25" />
            <body name="foot" pos="0.13 0 -0.35">
              <joint name="foot_joint" type="hinge" axis="0 -1 0" pos="-0.13 0 0.1" range="-45 45" />
              <geom name="foot" type="capsule" size="0.06" fromto="-0.26 0 0.1 0.13 0 0.1" friction="2 0.005 0.0001" />
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="thigh_joint" joint="thigh_joint" gear="200" />
    <motor name="leg_joint" joint="leg_joint" gear="200" />
    <motor name="lower_leg_joint" joint="lower_leg_joint" gear="200" />
    <motor name="foot_joint" joint="foot_joint" gear="200" />
  </actuator>
</mujoco>
