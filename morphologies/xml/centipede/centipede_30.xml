<mujoco model="centipede_30">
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
                <body name="torso_6" pos="0.5 0 0">
                  <joint name="body_6" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                  <joint name="bodyupdown_6" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                  <geom name="torso_6" type="sphere" size="0.25" density="100" />
                  <body name="legbody_12" pos="0 -0.28 0">
                    <joint name="lefthip_12" type="hinge" axis="0 0 1" range="-40 40" />
                    <geom name="legGeom_12" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                    <body name="frontFoot_12" pos="0 -0.28 0">
                      <joint name="ankle_12" type="hinge" axis="1 0 0" range="30 100" />
                      <geom name="footGeom_12" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                    </body>
                  </body>
                  <body name="legbody_13" pos="0 0.28 0">
                    <joint name="righthip_13" type="hinge" axis="0 0 1" range="-40 40" />
                    <geom name="legGeom_13" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                    <body name="frontFoot_13" pos="0 0.28 0">
                      <joint name="ankle_13" type="hinge" axis="-1 0 0" range="30 100" />
                      <geom name="footGeom_13" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                    </body>
                  </body>
                  <body name="torso_7" pos="0.5 0 0">
                    <joint name="body_7" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                    <joint name="bodyupdown_7" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                    <geom name="torso_7" type="sphere" size="0.25" density="100" />
                    <body name="legbody_14" pos="0 -0.28 0">
                      <joint name="lefthip_14" type="hinge" axis="0 0 1" range="-40 40" />
                      <geom name="legGeom_14" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                      <body name="frontFoot_14" pos="0 -0.28 0">
                        <joint name="ankle_14" type="hinge" axis="1 0 0" range="30 100" />
                        <geom name="footGeom_14" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                      </body>
                    </body>
                    <body name="legbody_15" pos="0 0.28 0">
                      <joint name="righthip_15" type="hinge" axis="0 0 1" range="-40 40" />
                      <geom name="legGeom_15" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                      <body name="frontFoot_15" pos="0 0.28 0">
                        <joint name="ankle_15" type="hinge" axis="-1 0 0" range="30 100" />
                        <geom name="footGeom_15" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                      </body>
                    </body>
                    <body name="torso_8" pos="0.5 0 0">
                      <joint name="body_8" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                      <joint name="bodyupdown_8" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                      <geom name="torso_8" type="sphere" size="0.25" density="100" />
                      <body name="legbody_16" pos="0 -0.28 0">
                        <joint name="lefthip_16" type="hinge" axis="0 0 1" range="-40 40" />
                        <geom name="legGeom_16" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                        <body name="frontFoot_16" pos="0 -0.28 0">
                          <joint name="ankle_16" type="hinge" axis="1 0 0" range="30 100" />
                          <geom name="footGeom_16" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                        </body>
                      </body>
                      <body name="legbody_17" pos="0 0.28 0">
                        <joint name="righthip_17" type="hinge" axis="0 0 1" range="-40 40" />
                        <geom name="legGeom_17" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                        <body name="frontFoot_17" pos="0 0.28 0">
                          <joint name="ankle_17" type="hinge" axis="-1 0 0" range="30 100" />
                          <geom name="footGeom_17" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                        </body>
                      </body>
                      <body name="torso_9" pos="0.5 0 0">
                        <joint name="body_9" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                        <joint name="bodyupdown_9" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                        <geom name="torso_9" type="sphere" size="0.25" density="100" />
                        <body name="legbody_18" pos="0 -0.28 0">
                          <joint name="lefthip_18" type="hinge" axis="0 0 1" range="-40 40" />
                          <geom name="legGeom_18" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                          <body name="frontFoot_18" pos="0 -0.28 0">
                            <joint name="ankle_18" type="hinge" axis="1 0 0" range="30 100" />
                            <geom name="footGeom_18" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                          </body>
                        </body>
                        <body name="legbody_19" pos="0 0.28 0">
                          <joint name="righthip_19" type="hinge" axis="0 0 1" range="-40 40" />
                          <geom name="legGeom_19" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                          <body name="frontFoot_19" pos="0 0.28 0">
                            <joint name="ankle_19" type="hinge" axis="-1 0 0" range="30 100" />
                            <geom name="footGeom_19" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                          </body>
                        </body>
                        <body name="torso_10" pos="0.5 0 0">
                          <joint name="body_10" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                          <joint name="bodyupdown_10" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                          <geom name="torso_10" type="sphere" size="0.25" density="100" />
                          <body name="legbody_20" pos="0 -0.28 0">
                            <joint name="lefthip_20" type="hinge" axis="0 0 1" range="-40 40" />
                            <geom name="legGeom_20" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                            <body name="frontFoot_20" pos="0 -0.28 0">
                              <joint name="ankle_20" type="hinge" axis="1 0 0" range="30 100" />
                              <geom name="footGeom_20" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                            </body>
                          </body>
                          <body name="legbody_21" pos="0 0.28 0">
                            <joint name="righthip_21" type="hinge" axis="0 0 1" range="-40 40" />
                            <geom name="legGeom_21" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                            <body name="frontFoot_21" pos="0 0.28 0">
                              <joint name="ankle_21" type="hinge" axis="-1 0 0" range="30 100" />
                              <geom name="footGeom_21" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                            </body>
                          </body>
                          <body name="torso_11" pos="0.5 0 0">
                            <joint name="body_11" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                            <joint name="bodyupdown_11" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                            <geom name="torso_11" type="sphere" size="0.25" density="100" />
                            <body name="legbody_22" pos="0 -0.28 0">
                              <joint name="lefthip_22" type="hinge" axis="0 0 1" range="-40 40" />
                              <geom name="legGeom_22" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                              <body name="frontFoot_22" pos="0 -0.28 0">
                                <joint name="ankle_22" type="hinge" axis="1 0 0" range="30 100" />
                                <geom name="footGeom_22" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                              </body>
                            </body>
                            <body name="legbody_23" pos="0 0.28 0">
                              <joint name="righthip_23" type="hinge" axis="0 0 1" range="-40 40" />
                              <geom name="legGeom_23" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                              <body name="frontFoot_23" pos="0 0.28 0">
                                <joint name="ankle_23" type="hinge" axis="-1 0 0" range="30 100" />
                                <geom name="footGeom_23" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                              </body>
                            </body>
                            <body name="torso_12" pos="0.5 0 0">
                              <joint name="body_12" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                              <joint name="bodyupdown_12" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                              <geom name="torso_12" type="sphere" size="0.25" density="100" />
                              <body name="legbody_24" pos="0 -0.28 0">
                                <joint name="lefthip_24" type="hinge" axis="0 0 1" range="-40 40" />
                                <geom name="legGeom_24" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                                <body name="frontFoot_24" pos="0 -0.28 0">
                                  <joint name="ankle_24" type="hinge" axis="1 0 0" range="30 100" />
                                  <geom name="footGeom_24" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                                </body>
                              </body>
                              <body name="legbody_25" pos="0 0.28 0">
                                <joint name="righthip_25" type="hinge" axis="0 0 1" range="-40 40" />
                                <geom name="legGeom_25" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                                <body name="frontFoot_25" pos="0 0.28 0">
                                  <joint name="ankle_25" type="hinge" axis="-1 0 0" range="30 100" />
                                  <geom name="footGeom_25" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                                </body>
                              </body>
                              <body name="torso_13" pos="0.5 0 0">
                                <joint name="body_13" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                                <joint name="bodyupdown_13" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                                <geom name="torso_13" type="sphere" size="0.25" density="100" />
                                <body name="legbody_26" pos="0 -0.28 0">
                                  <joint name="lefthip_26" type="hinge" axis="0 0 1" range="-40 40" />
                                  <geom name="legGeom_26" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                                  <body name="frontFoot_26" pos="0 -0.28 0">
                                    <joint name="ankle_26" type="hinge" axis="1 0 0" range="30 100" />
                                    <geom name="footGeom_26" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                                  </body>
                                </body>
                                <body name="legbody_27" pos="0 0.28 0">
                                  <joint name="righthip_27" type="hinge" axis="0 0 1" range="-40 40" />
                                  <geom name="legGeom_27" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                                  <body name="frontFoot_27" pos="0 0.28 0">
                                    <joint name="ankle_27" type="hinge" axis="-1 0 0" range="30 100" />
                                    <geom name="footGeom_27" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                                  </body>
                                </body>
                                <body name="torso_14" pos="0.5 0 0">
                                  <joint name="body_14" type="hinge" axis="0 0 1" pos="-0.25 0 0" range="-20 20" />
                                  <joint name="bodyupdown_14" type="hinge" axis="0 1 0" pos="-0.25 0 0" range="-10 30" />
                                  <geom name="torso_14" type="sphere" size="0.25" density="100" />
                                  <body name="legbody_28" pos="0 -0.28 0">
                                    <joint name="lefthip_28" type="hinge" axis="0 0 1" range="-40 40" />
                                    <geom name="legGeom_28" type="capsule" size="0.08" fromto="0 0 0 0 -0.28 0" />
                                    <body name="frontFoot_28" pos="0 -0.28 0">
                                      <joint name="ankle_28" type="hinge" axis="1 0 0" range="30 100" />
                                      <geom name="footGeom_28" type="capsule" size="0.08" fromto="0 0 0 0 -0.6 0" />
                                    </body>
                                  </body>
                                  <body name="legbody_29" pos="0 0.28 0">
                                    <joint name="righthip_29" type="hinge" axis="0 0 1" range="-40 40" />
                                    <geom name="legGeom_29" type="capsule" size="0.08" fromto="0 0 0 0 0.28 0" />
                                    <body name="frontFoot_29" pos="0 0.28 0">
                                      <joint name="ankle_29" type="hinge" axis="-1 0 0" range="30 100" />
                                      <geom name="footGeom_29" type="capsule" size="0.08" fromto="0 0 0 0 0.6 0" />
                                    </body>
                                  </body>
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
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
    <motor name="lefthip_12" joint="lefthip_12" gear="150" />
    <motor name="ankle_12" joint="ankle_12" gear="150" />
    <motor name="righthip_13" joint="righthip_13" gear="150" />
    <motor name="ankle_13" joint="ankle_13" gear="150" />
    <motor name="body_6" joint="body_6" gear="100" />
    <motor name="bodyupdown_6" joint="bodyupdown_6" gear="100" />
    <motor name="lefthip_14" joint="lefthip_14" gear="150" />
    <motor name="ankle_14" joint="ankle_14" gear="150" />
    <motor name="righthip_15" joint="righthip_15" gear="150" />
    <motor name="ankle_15" joint="ankle_15" gear="150" />
    <motor name="body_7" joint="body_7" gear="100" />
    <motor name="bodyupdown_7" joint="bodyupdown_7" gear="100" />
    <motor name="lefthip_16" joint="lefthip_16" gear="150" />
    <motor name="ankle_16" joint="ankle_16" gear="150" />
    <motor name="righthip_17" joint="righthip_17" gear="150" />
    <motor name="ankle_17" joint="ankle_17" gear="150" />
    <motor name="body_8" joint="body_8" gear="100" />
    <motor name="bodyupdown_8" joint="bodyupdown_8" gear="100" />
    <motor name="lefthip_18" joint="lefthip_18" gear="150" />
    <motor name="ankle_18" joint="ankle_18" gear="150" />
    <motor name="righthip_19" joint="righthip_19" gear="150" />
    <motor name="ankle_19" joint="ankle_19" gear="150" />
    <motor name="body_9" joint="body_9" gear="100" />
    <motor name="bodyupdown_9" joint="bodyupdown_9" gear="100" />
    <motor name="lefthip_20" joint="lefthip_20" gear="150" />
    <motor name="ankle_20" joint="ankle_20" gear="150" />
    <motor name="righthip_21" joint="righthip_21" gear="150" />
    <motor name="ankle_21" joint="ankle_21" gear="150" />
    <motor name="body_10" joint="body_10" gear="100" />
    <motor name="bodyupdown_10" joint="bodyupdown_10" gear="100" />
    <motor name="lefthip_22" joint="lefthip_22" gear="150" />
    <motor name="ankle_22" joint="ankle_22" gear="150" />
    <motor name="righthip_23" joint="righthip_23" gear="150" />
    <motor name="ankle_23" joint="ankle_23" gear="150" />
    <motor name="body_11" joint="body_11" gear="100" />
    <motor name="bodyupdown_11" joint="bodyupdown_11" gear="100" />
    <motor name="lefthip_24" joint="lefthip_24" gear="150" />
    <motor name="ankle_24" joint="ankle_24" gear="150" />
    <motor name="righthip_25" joint="righthip_25" gear="150" />
    <motor name="ankle_25" joint="ankle_25" gear="150" />
    <motor name="body_12" joint="body_12" gear="100" />
    <motor name="bodyupdown_12" joint="bodyupdown_12" gear="100" />
    <motor name="lefthip_26" joint="lefthip_26" gear="150" />
    <motor name="ankle_26" joint="ankle_26" gear="150" />
    <motor name="righthip_27" joint="righthip_27" gear="150" />
    <motor name="ankle_27" joint="ankle_27" gear="150" />
    <motor name="body_13" joint="body_13" gear="100" />
    <motor name="bodyupdown_13" joint="bodyupdown_13" gear="100" />
    <motor name="lefthip_28" joint="lefthip_28" gear="150" />
    <motor name="ankle_28" joint="ankle_28" gear="150" />
    <motor name="righthip_29" joint="righthip_29" gear="150" />
    <motor name="ankle_29" joint="ankle_29" gear="150" />
    <motor name="body_14" joint="body_14" gear="100" />
    <motor name="bodyupdown_14" joint="bodyupdown_14" gear="100" />
  </actuator>
</mujoco>
