<!-- Cart-pole swing-up and balance: 1 kg cart on a rail, 0.1 kg pole of length 1 m hinged on it,
     the pole starts hanging down. The motor pushes the cart with at most 10 N. -->
<mujoco model="cartpole">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <worldbody>
    <light pos="0 -3 3" dir="0 1 -1"/>
    <geom name="rail" type="box" size="3 0.01 0.01" pos="0 0 0" rgba="0.4 0.4 0.4 1"
          contype="0" conaffinity="0"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" damping="0.05"/>
      <geom name="cart_box" type="box" size="0.15 0.08 0.05" mass="1" rgba="0.2 0.4 0.8 1"
            contype="0" conaffinity="0"/>
      <body name="pole" pos="0 -0.1 0">
        <joint name="hinge" type="hinge" axis="0 1 0" damping="0.002"/>
        <geom name="pole_rod" type="capsule" fromto="0 0 0 0 0 1" size="0.02" mass="0.1"
              rgba="0.8 0.6 0.2 1" contype="0" conaffinity="0"/>
        <site name="tip" pos="0 0 1" size="0.01"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="force" joint="slider" gear="1" ctrlrange="-10 10"/>
  </actuator>
</mujoco>
