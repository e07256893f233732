<mujoco model="snake">
  <option timestep="0.01"/>
  <worldbody>
    <geom name="floor" type="plane" size="10 10 0.1"/>
    <body name="head" pos="0 0 0.1">
      <joint name="root" type="free"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.05"/>
      <body name="tail" pos="0 0 0">
        <joint name="bend" type="hinge" axis="0 0 1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 -0.3 0 0" size="0.05"/>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="bend" gear="5" ctrlrange="-1 1"/></actuator>
</mujoco>
