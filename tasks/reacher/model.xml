<!-- Planar 2-link reacher in the vertical x-z plane (gravity matters): two 0.3 m links of 0.5 kg,
     shoulder at the origin, a mocap target placed at random in the reachable annulus. -->
<mujoco model="reacher">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" gravity="0 0 -9.81"/>
  <default>
    <geom contype="0" conaffinity="0"/>
    <joint type="hinge" axis="0 1 0" damping="0.05"/>
  </default>
  <worldbody>
    <light pos="0 -2 2" dir="0 1 -1"/>
    <geom name="base" type="cylinder" fromto="0 0.05 0 0 0.02 0" size="0.04" rgba="0.4 0.4 0.4 1"/>
    <body name="upper_arm" pos="0 0 0">
      <joint name="shoulder"/>
      <geom name="upper_link" type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.5"
            rgba="0.2 0.6 0.8 1"/>
      <body name="forearm" pos="0.3 0 0">
        <joint name="elbow"/>
        <geom name="fore_link" type="capsule" fromto="0 0 0 0.3 0 0" size="0.018" mass="0.5"
              rgba="0.2 0.8 0.6 1"/>
        <site name="fingertip" pos="0.3 0 0" size="0.02" rgba="0.9 0.9 0.1 1"/>
      </body>
    </body>
    <body name="target" mocap="true" pos="0.3 0 0.3">
      <geom name="target_ball" type="sphere" size="0.025" rgba="0.9 0.2 0.2 0.7"/>
      <site name="target" pos="0 0 0" size="0.01"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_motor" joint="shoulder" gear="1" ctrlrange="-6 6"/>
    <motor name="elbow_motor" joint="elbow" gear="1" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
