<mujoco model="cheetah_4_front">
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
      </body>
      <body name="fthigh" pos="0.5 0 0">
        <joint name="fthigh" type="hinge" axis="0 1 0" pos="0 0 0" range="-1 0.7" stiffness="180" damping="4.5" />
        <geom name="fthigh" type="capsule" size="0.046 0.133" pos="-0.07 0 -0.12" axisangle="0 1 0 0.52" />
        <body name="fshin" pos="-0.14 0 -0.24">
          <joint name="fshin" type="hinge" axis="0 1 0" pos="0 0 0" range="-1.2 0.87" stiffness="120" damping="3" />
          <geom name="fshin" type="capsule" size="0.046 0.106" pos="0.065 0 -0.09" axisangle="0 1 0 -0.6" />
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120" />
    <motor name="fthigh" joint="fthigh" gear="120" />
    <motor name="fshin" joint="fshin" gear="60" />
  </actuator>
</mujoco>
