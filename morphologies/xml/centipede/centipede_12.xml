<mujoco model="centipede_12">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true" />
  <option timestep="0.01" integrator="RK4" />
  <custom>
    <text name="amorph_family" data="centipede" />
  </custom>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1=".2 .3 .4" rgb2=".1 .15 .2" />
    <material name="grid" texture="grid" texrepeat="20 20" reflectance=".1" />
  </asset>
  <default>
    <joint limited="true" armature="1" damping="1" />
    <geom density="25" friction="1.5 0.1 0.1" contype="1" conaffinity="0" condim="3" margin="0.01" />
    <motor ctrlrange="-1 1" />
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="50 50 0.1" material="grid" contype="1" conaffinity="1" friction="1.5 0.1 0.1" condim="3" />
    <body name="torso_0" pos="0 0 0.75">
      <joint name="root" type="free" limited="false" armature="0" damping="0" />
      <geom name="torso_0" type="sphere" size="0.25" density="100" />
      <body name="legbody_0" pos="0 -0.28 0">
        <joint name="lefthip_0" type="hinge" axis="0 0 1" range="-40 40" />
        <geom name="legGeom_0" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
        <body name="frontFoot_0" pos="0 -0.28 0">
          <joint name="ankle_0" type="hinge" axis="1 0 0" range="30 100" />
          <geom name="footGeom_0" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
        </body>
      </body>
      <body name="legbody_1" pos="0 0.28 0">
        <joint name="righthip_1" type="hinge" axis="0 0 1" range="-40 40" />
        <geom name="legGeom_1" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
        <body name="frontFoot_1" pos="0 0.28 0">
          <joint name="ankle_1" type="hinge" axis="-1 0 0" range="30 100" />
          <geom name="footGeom_1" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
        </body>
      </body>
      <body name="torso_1" pos="0.5 0 0">
        <joint name="body_1" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
        <joint name="bodyupdown_1" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
        <geom name="torso_1" type="sphere" size="0.25" density="100" />
        <body name="legbody_2" pos="0 -0.28 0">
          <joint name="lefthip_2" type="hinge" axis="0 0 1" range="-40 40" />
          <geom name="legGeom_2" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
          <body name="frontFoot_2" pos="0 -0.28 0">
            <joint name="ankle_2" type="hinge" axis="1 0 0" range="30 100" />
            <geom name="footGeom_2" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
          </body>
        </body>
        <body name="legbody_3" pos="0 0.28 0">
          <joint name="righthip_3" type="hinge" axis="0 0 1" range="-40 40" />
          <geom name="legGeom_3" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
          <body name="frontFoot_3" pos="0 0.28 0">
            <joint name="ankle_3" type="hinge" axis="-1 0 0" range="30 100" />
            <geom name="footGeom_3" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
          </body>
        </body>
        <body name="torso_2" pos="0.5 0 0">
          <joint name="body_2" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
          <joint name="bodyupdown_2" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
          <geom name="torso_2" type="sphere" size="0.25" density="100" />
          <body name="legbody_4" pos="0 -0.28 0">
            <joint name="lefthip_4" type="hinge" axis="0 0 1" range="-40 40" />
            <geom name="legGeom_4" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
            <body name="frontFoot_4" pos="0 -0.28 0">
              <joint name="ankle_4" type="hinge" axis="1 0 0" range="30 100" />
              <geom name="footGeom_4" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
            </body>
          </body>
          <body name="legbody_5" pos="0 0.28 0">
            <joint name="righthip_5" type="hinge" axis="0 0 1" range="-40 40" />
            <geom name="legGeom_5" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
            <body name="frontFoot_5" pos="0 0.28 0">
              <joint name="ankle_5" type="hinge" axis="-1 0 0" range="30 100" />
              <geom name="footGeom_5" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
            </body>
          </body>
          <body name="torso_3" pos="0.5 0 0">
            <joint name="body_3" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
            <joint name="bodyupdown_3" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
            <geom name="torso_3" type="sphere" size="0.25" density="100" />
            <body name="legbody_6" pos="0 -0.28 0">
              <joint name="lefthip_6" type="hinge" axis="0 0 1" range="-40 40" />
              <geom name="legGeom_6" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
              <body name="frontFoot_6" pos="0 -0.28 0">
                <joint name="ankle_6" type="hinge" axis="1 0 0" range="30 100" />
                <geom name="footGeom_6" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
              </body>
            </body>
            <body name="legbody_7" pos="0 0.28 0">
              <joint name="righthip_7" type="hinge" axis="0 0 1" range="-40 40" />
              <geom name="legGeom_7" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
              <body name="frontFoot_7" pos="0 0.28 0">
                <joint name="ankle_7" type="hinge" axis="-1 0 0" range="30 100" />
                <geom name="footGeom_7" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
              </body>
            </body>
            <body name="torso_4" pos="0.5 0 0">
              <joint name="body_4" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
              <joint name="bodyupdown_4" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
              <geom name="torso_4" type="sphere" size="0.25" density="100" />
              <body name="legbody_8" pos="0 -0.28 0">
                <joint name="lefthip_8" type="hinge" axis="0 0 1" range="-40 40" />
                <geom name="legGeom_8" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                <body name="frontFoot_8" pos="0 -0.28 0">
                  <joint name="ankle_8" type="hinge" axis="1 0 0" range="30 100" />
                  <geom name="footGeom_8" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                </body>
              </body>
              <body name="legbody_9" pos="0 0.28 0">
                <joint name="righthip_9" type="hinge" axis="0 0 1" range="-40 40" />
                <geom name="legGeom_9" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                <body name="frontFoot_9" pos="0 0.28 0">
                  <joint name="ankle_9" type="hinge" axis="-1 0 0" range="30 100" />
                  <geom name="footGeom_9" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                </body>
              </body>
              <body name="torso_5" pos="0.5 0 0">
                <joint name="body_5" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                <joint name="bodyupdown_5" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                <geom name="torso_5" type="sphere" size="0.25" density="100" />
                <body name="legbody_10" pos="0 -0.28 0">
                  <joint name="lefthip_10" type="hinge" axis="0 0 1" range="-40 40" />
                  <geom name="legGeom_10" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                  <body name="frontFoot_10" pos="0 -0.28 0">
                    <joint name="ankle_10" type="hinge" axis="1 0 0" range="30 100" />
                    <geom name="footGeom_10" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                  </body>
                </body>
                <body name="legbody_11" pos="0 0.28 0">
                  <joint name="righthip_11" type="hinge" axis="0 0 1" range="-40 40" />
                  <geom name="legGeom_11" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                  <body name="frontFoot_11" pos="0 0.28 0">
                    <joint name="ankle_11" type="hinge" axis="-1 0 0" range="30 100" />
                    <geom name="footGeom_11" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="lefthip_0" joint="lefthip_0" gear="150" />
    <motor name="ankle_0" joint="ankle_0" gear="150" />
    <motor name="righthip_1" joint="righthip_1" gear="150" />
    <motor name="ankle_1" joint="ankle_1" gear="150" />
    <motor name="lefthip_2" joint="lefthip_2" gear="150" />
    <motor name="ankle_2" joint="ankle_2" gear="150" />
    <motor name="righthip_3" joint="righthip_3" gear="150" />
    <motor name="ankle_3" joint="ankle_3" gear="150" />
    <motor name="body_1" joint="body_1" gear="100" />
    <motor name="bodyupdown_1" joint="bodyupdown_1" gear="100" />
    <motor name="lefthip_4" joint="lefthip_4" gear="150" />
    <motor name="ankle_4" joint="ankle_4" gear="150" />
    <motor name="righthip_5" joint="righthip_5" gear="150" />
    <motor name="ankle_5" joint="ankle_5" gear="150" />
    <motor name="body_2" joint="body_2" gear="100" />
    <motor name="bodyupdown_2" joint="bodyupdown_2" gear="100" />
    <motor name="lefthip_6" joint="lefthip_6" gear="150" />
    <motor name="ankle_6" joint="ankle_6" gear="150" />
    <motor name="righthip_7" joint="righthip_7" gear="150" />
    <motor name="ankle_7" joint="ankle_7" gear="150" />
    <motor name="body_3" joint="body_3" gear="100" />
    <motor name="bodyupdown_3" joint="bodyupdown_3" gear="100" />
    <motor name="lefthip_8" joint="lefthip_8" gear="150" />
    <motor name="ankle_8" joint="ankle_8" gear="150" />
    <motor name="righthip_9" joint="righthip_9" gear="150" />
    <motor name="ankle_9" joint="ankle_9" gear="150" />
    <motor name="body_4" joint="body_4" gear="100" />
    <motor name="bodyupdown_4" joint="bodyupdown_4" gear="100" />
    <motor name="lefthip_10" joint="lefthip_10" gear="150" />
    <motor name="ankle_10" joint="ankle_10" gear="150" />
    <motor name="righthip_11" joint="righthip_11" gear="150" />
    <motor name="ankle_11" joint="ankle_11" gear="150" />
    <motor name="body_5" joint="body_5" gear="100" />
    <motor name="bodyupdown_5" joint="bodyupdown_5" gear="100" />
  </actuator>
</mujoco>
