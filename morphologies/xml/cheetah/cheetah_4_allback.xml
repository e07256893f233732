<mujoco model="cheetah_4_allback">
  <compiler angle="radian" inertiafromgeom="true" autolimits="true" />
  <option timestep="0.01" integrator="Euler" />
  <custom>
    <text name="amorph_family" data="cheetah" />
  </custom>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1=".2 .3 .4" rgb2=".1 .15 .2" />
    <material name="grid" texture="grid" texrepeat="20 20" reflectance=".1" />
  </asset>
  <default>
    <joint armature="0.1" />
    <geom density="1000" friction="0.4 0.1 0.1" contype="1" conaffinity="0" condim="3" />
    <motor ctrlrange="-1 1" />
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="50 50 0.1" material="grid" contype="1" conaffinity="1" friction="0.4 0.1 0.1" condim="3" />
    <body name="torso" pos="0 0 0.7">
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -0.7" limited="false" stiffness="0" damping="0" armature="0" />
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -0.7" ref="0" limited="false" stiffness="0" damping="0" armature="0" />
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0" limited="false" stiffness="0" damping="0" armature="0" />
      <geom name="torso" type="capsule" size="0.046" fromto="-0.5 0 0 0.5 0 0" />
      <geom name="torso_1" type="capsule" size="0.046 0.15" pos="0.6 0 0.1" axisangle="0 1 0 0.87" />
      <body name="bthigh" pos="-0.5 0 0">
        <joint name="bthigh" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.52 1.05" stiffness="240" damping="6" />
        <geom name="bthigh" type="capsule" size="0.046 0.145" pos="0.1 0 -0.13" axisangle="0 1 0 -3.8" />
        <body name="bshin" pos="0.16 0 -0.25">
          <joint name="bshin" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.785 0.785" stiffness="180" damping="4.5" />
          <geom name="bshin" type="capsule" size="0.046 0.15" pos="-0.14 0 -0.07" axisangle="0 1 0 -2.03" />
          <body name="bfoot" pos="-0.28 0 -0.14">
            <joint name="bfoot" type="hinge" axis="0 1 0" pos="0 0 0" range="-0.4 0.785" stiffness="120" damping="3" />
            <geom name="bfoot" type="capsule" size="0.046 0.094" pos="0.03 0 -0.097" axisangle="0 1 0 -0.27" />
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120" />
    <motor name="bshin" joint="bshin" gear="90" />
    <motor name="bfoot" joint="bfoot" gear="60" />
  </actuator>
</mujoco>
