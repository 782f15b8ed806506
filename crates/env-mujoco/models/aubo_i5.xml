<!-- AuboReach's dynamic arm (docs/tasks.md): the four joints of an Aubo i5 that the task
     drives (shoulder, upper arm, forearm, wrist 1) on its 0.21 m base, shoulder 0.0985 m
     above the base, upper arm 0.408 m, forearm 0.376 m; each joint limited to ±1.7 rad and
     driven by a position servo whose target the task re-bases on the measured angle every
     step (q + 0.05·a), so the arm accelerates, lags and coasts. Gravity is compensated, as
     the arm's controller does; the links do not collide (a joint-space reaching task).
     Units: metres, kilograms, seconds, radians. -->
<mujoco model="aubo_i5">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0 0 -9.81" integrator="implicitfast"/>
  <default>
    <joint type="hinge" range="-1.7 1.7" limited="true" damping="15" armature="0.1"/>
    <geom type="capsule" contype="0" conaffinity="0" rgba="0.75 0.75 0.8 1"/>
    <position kp="300" ctrlrange="-1.7 1.7" ctrllimited="true"/>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.8 0.8 0.8 1"/>
    <body name="base">
      <geom name="base" type="cylinder" size="0.08 0.105" pos="0 0 0.105" mass="5"/>
      <body name="shoulder_link" pos="0 0 0.21" gravcomp="1">
        <joint name="shoulder" axis="0 0 1"/>
        <geom name="shoulder" type="cylinder" size="0.065 0.049" pos="0 0 0.049" mass="2.5"/>
        <body name="upper_arm_link" pos="0 0 0.0985" gravcomp="1">
          <joint name="upper_arm" axis="0 1 0"/>
          <geom name="upper_arm" fromto="0 0 0 0 0 0.408" size="0.05" mass="4.5"/>
          <body name="forearm_link" pos="0 0 0.408" gravcomp="1">
            <joint name="forearm" axis="0 1 0"/>
            <geom name="forearm" fromto="0 0 0 0 0 0.376" size="0.04" mass="2.5"/>
            <body name="wrist1_link" pos="0 0 0.376" gravcomp="1">
              <joint name="wrist1" axis="0 1 0"/>
              <geom name="wrist1" fromto="0 0 0 0 0 0.12" size="0.035" mass="1.2"/>
              <site name="tool" pos="0 0 0.12" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="shoulder" joint="shoulder"/>
    <position name="upper_arm" joint="upper_arm"/>
    <position name="forearm" joint="forearm"/>
    <position name="wrist1" joint="wrist1"/>
  </actuator>
</mujoco>
