<mujoco model="humanoid_2d_8_right_knee">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true" />
  <option timestep="0.002" integrator="RK4" />
  <custom>
    <text name="amorph_family" data="humanoid" />
    <numeric name="amorph_healthy_z" data="0.4 2.1" />
  </custom>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1=".2 .3 .4" rgb2=".1 .15 .2" />
    <material name="grid" texture="grid" texrepeat="20 20" reflectance=".1" />
  </asset>
  <default>
    <joint />
    <geom density="1000" friction="0.7 0.1 0.1" contype="1" conaffinity="0" condim="3" />
    <motor ctrlrange="-1 1" />
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="50 50 0.1" material="grid" contype="1" conaffinity="1" friction="0.7 0.1 0.1" condim="3" />
    <body name="torso" pos="0 0 1.4">
      <joint name="abdomen_x" type="slide" axis="1 0 0" pos="0 0 -1.4" limited="false" stiffness="0" damping="0" armature="0.02" />
      <joint name="abdomen_z" type="slide" axis="0 0 1" pos="0 0 -1.4" ref="1.25" limited="false" stiffness="0" damping="0" armature="0.02" />
      <joint name="abdomen_y" type="hinge" axis="0 1 0" pos="0 0 1.1" limited="false" stiffness="0" damping="0" armature="0.02" />
      <geom name="torso" type="capsule" size="0.07" fromto="0 -0.07 0 0 0.07 0" />
      <geom name="torso_1" type="sphere" size="0.09" pos="0 0 0.19" />
      <geom name="torso_2" type="capsule" size="0.06" fromto="-0.01 -0.06 -0.12 -0.01 0.06 -0.12" />
      <geom name="torso_3" type="capsule" size="0.06" fromto="-0.01 -0.06 -0.26 -0.01 0.06 -0.26" />
      <geom name="torso_4" type="capsule" size="0.09" fromto="-0.02 -0.07 -0.425 -0.02 0.07 -0.425" />
      <body name="right_thigh" pos="0 -0.1 -0.465">
        <joint name="right_hip_y" type="hinge" axis="0 1 0" pos="0 0 0" range="-110 20" stiffness="20" damping="5" armature="0.008" />
        <geom name="right_thigh" type="capsule" size="0.06" fromto="0 0 0 0 0.01 -0.34" />
      </body>
      <body name="left_thigh" pos="0 0.1 -0.465">
        <joint name="left_hip_y" type="hinge" axis="0 1 0" pos="0 0 0" range="-110 20" stiffness="20" damping="5" armature="0.01" />
        <geom name="left_thigh" type="capsule" size="0.06" fromto="0 0 0 0 -0.01 -0.34" />
        <body name="left_shin" pos="0 -0.01 -0.403">
          <joint name="left_knee" type="hinge" axis="0 -1 0" pos="0 0 0.02" range="-160 -2" stiffness="1" damping="1" armature="0.006" />
          <geom name="left_shin" type="capsule" size="0.049" fromto="0 0 0 0 0 -0.3" />
          <geom name="left_shin_1" type="sphere" size="0.075" pos="0 0 -0.35" />
        </body>
      </body>
      <body name="right_upper_arm" pos="0 -0.17 0.06">
        <joint name="right_shoulder1" type="hinge" axis="0 -1 0" pos="0 0 0" range="-85 60" stiffness="1" damping="1" armature="0.006" />
        <geom name="right_upper_arm" type="capsule" size="0.04" fromto="0 0 0 0.16 -0.16 -0.16" />
        <body name="right_lower_arm" pos="0.18 -0.18 -0.18">
          <joint name="right_elbow" type="hinge" axis="0 -1 0" pos="0 0 0" range="-90 50" stiffness="0" damping="1" armature="0.0028" />
          <geom name="right_lower_arm" type="capsule" size="0.031" fromto="0.01 0.01 0.01 0.17 0.17 0.17" />
          <geom name="right_lower_arm_1" type="sphere" size="0.04" pos="0.18 0.18 0.18" />
        </body>
      </body>
      <body name="left_upper_arm" pos="0 0.17 0.06">
        <joint name="left_shoulder1" type="hinge" axis="0 -1 0" pos="0 0 0" range="-60 85" stiffness="1" damping="1" armature="0.006" />
        <geom name="left_upper_arm" type="capsule" size="0.04" fromto="0 0 0 0.16 0.16 -0.16" />
        <body name="left_lower_arm" pos="0.18 0.18 -0.18">
          <joint name="left_elbow" type="hinge" axis="0 -1 0" pos="0 0 0" range="-90 50" stiffness="0" damping="1" armature="0.0028" />
          <geom name="left_lower_arm" type="capsule" size="0.031" fromto="0.01 -0.01 0.01 0.17 -0.17 0.17" />
          <geom name="left_lower_arm_1" type="sphere" size="0.04" pos="0.18 -0.18 0.18" />
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="right_hip_y" joint="right_hip_y" gear="150" />
    <motor name="left_hip_y" joint="left_hip_y" gear="150" />
    <motor name="left_knee" joint="left_knee" gear="100" />
    <motor name="right_shoulder1" joint="right_shoulder1" gear="12.5" />
    <motor name="right_elbow" joint="right_elbow" gear="12.5" />
    <motor name="left_shoulder1" joint="left_shoulder1" gear="12.5" />
    <motor name="left_elbow" joint="left_elbow" gear="12.5" />
  </actuator>
</mujoco>
