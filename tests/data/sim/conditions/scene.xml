<!-- A small world for tests/sim/test_conditions.cpp (hand-written): a table (top z = 0.685), a block, an open
     tray (bottom plate + four walls, inner 0.16 x 0.16 m, 0.05 m high), three beads (free spheres, not task
     objects) and a camera. The arm is added by sim::compose_scene. -->
<mujoco model="conditions_test">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicit" cone="elliptic" impratio="5"/>
  <visual><global offwidth="640" offheight="480"/></visual>
  <worldbody>
    <light name="key" pos="0 0 2.5" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="3 3 0.1"/>
    <body name="table" pos="-0.25 0 0.3425">
      <geom name="table_top" type="box" size="0.6 0.6 0.3425" friction="0.8 0.01 0.001"/>
    </body>
    <body name="block" pos="-0.25 -0.2 0.705">
      <freejoint/>
      <geom name="block_geom" type="box" size="0.04 0.02 0.02" mass="0.1"/>
    </body>
    <body name="tray" pos="-0.25 0.15 0.685">
      <freejoint/>
      <geom type="box" size="0.09 0.09 0.005" pos="0 0 0.005" mass="0.3"/>
      <geom type="box" size="0.005 0.09 0.025" pos="0.085 0 0.035" mass="0.05"/>
      <geom type="box" size="0.005 0.09 0.025" pos="-0.085 0 0.035" mass="0.05"/>
      <geom type="box" size="0.09 0.005 0.025" pos="0 0.085 0.035" mass="0.05"/>
      <geom type="box" size="0.09 0.005 0.025" pos="0 -0.085 0.035" mass="0.05"/>
    </body>
    <body name="bead0" pos="-0.05 -0.2 0.695"><freejoint/><geom type="sphere" size="0.01" mass="0.005"/></body>
    <body name="bead1" pos="-0.05 -0.1 0.695"><freejoint/><geom type="sphere" size="0.01" mass="0.005"/></body>
    <body name="bead2" pos="-0.05 0.0 0.695"><freejoint/><geom type="sphere" size="0.01" mass="0.005"/></body>
    <camera name="top" pos="-0.2 0 1.6" xyaxes="0 -1 0 1 0 0"/>
  </worldbody>
</mujoco>
