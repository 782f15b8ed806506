<!-- DoorOpening (docs/tasks.md): a door on a vertical hinge with a handle (positive angles
     swing it away from the gripper, so it opens by pushing), and the end effector: a sphere
     welded to a mocap body that is moved 0.05 m per unit action from where the sphere is,
     as Fetch's gripper (the arm carrying it is not observed, as in the Fetch tasks). The
     weld is softer than the tip's contacts, so a blocked tip pushes instead of passing
     through. Units: metres, seconds, radians. -->
<mujoco model="door">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0 0 -9.81"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.8 0.8 0.8 1"/>
    <body name="frame" pos="1.0 0 0.55">
      <geom name="post" type="box" size="0.02 0.02 0.55" pos="0 -0.25 0" rgba="0.4 0.3 0.2 1"/>
      <body name="door" pos="0 -0.2 0">
        <joint name="hinge" type="hinge" axis="0 0 -1" pos="0 0 0" range="0 1.75" limited="true" damping="2" armature="0.01"/>
        <geom name="panel" type="box" size="0.02 0.2 0.5" pos="0 0.2 0" mass="5" rgba="0.6 0.45 0.3 1"/>
        <geom name="handle" type="box" size="0.03 0.01 0.08" pos="-0.05 0.34 0" mass="0.2" rgba="0.7 0.7 0.7 1"/>
        <site name="target" pos="-0.09 0.34 0" size="0.01"/>
      </body>
    </body>
    <body name="mocap" mocap="true" pos="0.6 0.1 0.55"/>
    <body name="gripper" pos="0.6 0.1 0.55" gravcomp="1">
      <freejoint name="gripper"/>
      <geom name="tip" type="sphere" size="0.02" mass="0.5" solref="0.004 1" rgba="0.2 0.2 0.8 1"/>
      <site name="grip" pos="0 0 0" size="0.01"/>
    </body>
  </worldbody>
  <equality>
    <weld body1="mocap" body2="gripper" solref="0.02 1"/>
  </equality>
</mujoco>
