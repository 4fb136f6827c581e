<!-- Pendulum swing-up: a 1 kg bob on a 0.5 m massless rod. Gravity torque m*g*l = 4.9 N m, the
     motor gives at most 2 N m, so the expert has to pump energy before it can balance. -->
<mujoco model="pendulum">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <visual><global offwidth="640" offheight="480"/></visual>
  <worldbody>
    <light pos="0 -2 2" dir="0 1 -1"/>
    <geom name="base" type="box" size="0.05 0.05 0.05" pos="0 0.08 0" rgba="0.4 0.4 0.4 1"/>
    <body name="pole" pos="0 0 0">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.01"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 0.5" size="0.015" mass="0"
            rgba="0.8 0.6 0.2 1"/>
      <geom name="bob" type="sphere" pos="0 0 0.5" size="0.05" mass="1" rgba="0.9 0.2 0.2 1"/>
      <site name="tip" pos="0 0 0.5" size="0.01"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="torque" joint="hinge" gear="1" ctrlrange="-2.5 2.5"/>
  </actuator>
</mujoco>
