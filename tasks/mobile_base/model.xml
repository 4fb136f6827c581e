<!-- A differential-drive mobile base on a 6 x 6 m floor with walls: a 0.15 m radius disc driven by
     a forward-speed and a yaw-rate velocity servo on its own frame (a third servo, always at
     zero, holds the sideways speed at zero: the base rolls only where it points, as a
     differential drive does), a ring of 36 rangefinders (the laser, every 10 degrees), a gyro and
     an accelerometer (the IMU). Three cylinder obstacles and the goal are mocap bodies that the
     task places at random at every reset. -->
<mujoco model="mobile_base">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" gravity="0 0 -9.81"/>
  <default>
    <geom contype="1" conaffinity="1" friction="0.5 0.005 0.0001"/>
  </default>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="3.2 3.2 0.1" rgba="0.85 0.85 0.8 1" contype="0"
          conaffinity="0"/>
    <geom name="wall_north" type="box" pos="0 3.05 0.2" size="3.1 0.05 0.2" rgba="0.5 0.5 0.5 1"/>
    <geom name="wall_south" type="box" pos="0 -3.05 0.2" size="3.1 0.05 0.2" rgba="0.5 0.5 0.5 1"/>
    <geom name="wall_east" type="box" pos="3.05 0 0.2" size="0.05 3.1 0.2" rgba="0.5 0.5 0.5 1"/>
    <geom name="wall_west" type="box" pos="-3.05 0 0.2" size="0.05 3.1 0.2" rgba="0.5 0.5 0.5 1"/>
    <body name="base" pos="-1.5 0 0.1">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <joint name="base_y" type="slide" axis="0 1 0"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1"/>
      <geom name="chassis" type="cylinder" size="0.15 0.06" mass="5" rgba="0.2 0.4 0.8 1"/>
      <geom name="nose" type="box" pos="0.11 0 0.065" size="0.03 0.02 0.005" mass="0.01"
            rgba="1 1 1 1" contype="0" conaffinity="0"/>
      <site name="base" pos="0 0 0" size="0.01"/>
      <site name="imu" pos="0 0 0.02" size="0.01"/>
      <body name="laser" pos="0.05 0 0.0">
        <geom name="laser_head" type="cylinder" pos="0 0 0.09" size="0.03 0.03" mass="0.1"
              rgba="0.1 0.1 0.1 1" contype="0" conaffinity="0"/>
        <site name="laser" pos="0 0 0.12" size="0.01"/>
        <site name="ray00" pos="0 0 0.12" zaxis="-1.000000 -0.000000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray01" pos="0 0 0.12" zaxis="-0.984808 -0.173648 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray02" pos="0 0 0.12" zaxis="-0.939693 -0.342020 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray03" pos="0 0 0.12" zaxis="-0.866025 -0.500000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray04" pos="0 0 0.12" zaxis="-0.766044 -0.642788 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray05" pos="0 0 0.12" zaxis="-0.642788 -0.766044 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray06" pos="0 0 0.12" zaxis="-0.500000 -0.866025 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray07" pos="0 0 0.12" zaxis="-0.342020 -0.939693 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray08" pos="0 0 0.12" zaxis="-0.173648 -0.984808 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray09" pos="0 0 0.12" zaxis="0.000000 -1.000000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray10" pos="0 0 0.12" zaxis="0.173648 -0.984808 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray11" pos="0 0 0.12" zaxis="0.342020 -0.939693 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray12" pos="0 0 0.12" zaxis="0.500000 -0.866025 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray13" pos="0 0 0.12" zaxis="0.642788 -0.766044 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray14" pos="0 0 0.12" zaxis="0.766044 -0.642788 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray15" pos="0 0 0.12" zaxis="0.866025 -0.500000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray16" pos="0 0 0.12" zaxis="0.939693 -0.342020 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray17" pos="0 0 0.12" zaxis="0.984808 -0.173648 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray18" pos="0 0 0.12" zaxis="1.000000 0.000000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray19" pos="0 0 0.12" zaxis="0.984808 0.173648 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray20" pos="0 0 0.12" zaxis="0.939693 0.342020 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray21" pos="0 0 0.12" zaxis="0.866025 0.500000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray22" pos="0 0 0.12" zaxis="0.766044 0.642788 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray23" pos="0 0 0.12" zaxis="0.642788 0.766044 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray24" pos="0 0 0.12" zaxis="0.500000 0.866025 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray25" pos="0 0 0.12" zaxis="0.342020 0.939693 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray26" pos="0 0 0.12" zaxis="0.173648 0.984808 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray27" pos="0 0 0.12" zaxis="0.000000 1.000000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray28" pos="0 0 0.12" zaxis="-0.173648 0.984808 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray29" pos="0 0 0.12" zaxis="-0.342020 0.939693 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray30" pos="0 0 0.12" zaxis="-0.500000 0.866025 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray31" pos="0 0 0.12" zaxis="-0.642788 0.766044 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray32" pos="0 0 0.12" zaxis="-0.766044 0.642788 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray33" pos="0 0 0.12" zaxis="-0.866025 0.500000 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray34" pos="0 0 0.12" zaxis="-0.939693 0.342020 0" size="0.005" rgba="1 0.5 0 0.3"/>
        <site name="ray35" pos="0 0 0.12" zaxis="-0.984808 0.173648 0" size="0.005" rgba="1 0.5 0 0.3"/>
      </body>
    </body>
    <body name="goal" mocap="true" pos="1.5 0 0.1">
      <site name="goal" pos="0 0 0" type="cylinder" size="0.1 0.005" rgba="0.1 0.8 0.2 0.6"/>
    </body>
    <body name="obstacle0" mocap="true" pos="0 0 0.2">
      <geom name="obstacle0" type="cylinder" size="0.2 0.2" rgba="0.8 0.3 0.2 1"/>
    </body>
    <body name="obstacle1" mocap="true" pos="0 1 0.2">
      <geom name="obstacle1" type="cylinder" size="0.2 0.2" rgba="0.8 0.3 0.2 1"/>
    </body>
    <body name="obstacle2" mocap="true" pos="0 -1 0.2">
      <geom name="obstacle2" type="cylinder" size="0.2 0.2" rgba="0.8 0.3 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="forward" site="base" gear="1 0 0 0 0 0" kv="60" ctrlrange="-0.6 0.6"/>
    <velocity name="turn" site="base" gear="0 0 0 0 0 1" kv="2" ctrlrange="-2 2"/>
    <velocity name="no_sideways" site="base" gear="0 1 0 0 0 0" kv="200"/>
  </actuator>
  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accelerometer" site="imu"/>
    <framequat name="imu_orientation" objtype="site" objname="imu"/>
    <rangefinder name="ray00" site="ray00"/>
    <rangefinder name="ray01" site="ray01"/>
    <rangefinder name="ray02" site="ray02"/>
    <rangefinder name="ray03" site="ray03"/>
    <rangefinder name="ray04" site="ray04"/>
    <rangefinder name="ray05" site="ray05"/>
    <rangefinder name="ray06" site="ray06"/>
    <rangefinder name="ray07" site="ray07"/>
    <rangefinder name="ray08" site="ray08"/>
    <rangefinder name="ray09" site="ray09"/>
    <rangefinder name="ray10" site="ray10"/>
    <rangefinder name="ray11" site="ray11"/>
    <rangefinder name="ray12" site="ray12"/>
    <rangefinder name="ray13" site="ray13"/>
    <rangefinder name="ray14" site="ray14"/>
    <rangefinder name="ray15" site="ray15"/>
    <rangefinder name="ray16" site="ray16"/>
    <rangefinder name="ray17" site="ray17"/>
    <rangefinder name="ray18" site="ray18"/>
    <rangefinder name="ray19" site="ray19"/>
    <rangefinder name="ray20" site="ray20"/>
    <rangefinder name="ray21" site="ray21"/>
    <rangefinder name="ray22" site="ray22"/>
    <rangefinder name="ray23" site="ray23"/>
    <rangefinder name="ray24" site="ray24"/>
    <rangefinder name="ray25" site="ray25"/>
    <rangefinder name="ray26" site="ray26"/>
    <rangefinder name="ray27" site="ray27"/>
    <rangefinder name="ray28" site="ray28"/>
    <rangefinder name="ray29" site="ray29"/>
    <rangefinder name="ray30" site="ray30"/>
    <rangefinder name="ray31" site="ray31"/>
    <rangefinder name="ray32" site="ray32"/>
    <rangefinder name="ray33" site="ray33"/>
    <rangefinder name="ray34" site="ray34"/>
    <rangefinder name="ray35" site="ray35"/>
  </sensor>
</mujoco>
