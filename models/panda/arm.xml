<!-- Franka Emika Panda arm with its parallel gripper, written for rekep (not derived from any vendor MJCF).

     Kinematics: Franka's published modified (Craig) DH parameters; each link body is the DH frame of its joint,
     so link_i's pos/quat is the fixed transform of joint i and every hinge turns about its local z.
       joint  a(i-1)   d(i)    alpha(i-1)       joint  a(i-1)   d(i)    alpha(i-1)
       1      0        0.333   0                5      -0.0825  0.384   -pi/2
       2      0        0       -pi/2            6      0        0        pi/2
       3      0        0.316    pi/2            7      0.088    0        pi/2
       4      0.0825   0        pi/2            flange d = 0.107 along link7 z
     Limits: Franka datasheet (position, rad; velocity, rad/s in the custom numeric `velocity_limit`).
     Inertial data: the identified, physically feasible parameters of Gaz et al., "Dynamic Identification of the
     Franka Emika Panda Robot With Retrieval of Feasible Parameters Using Penalty-Based Optimization", RA-L 2019
     (as published in franka_description); hand and fingers from Franka's hand datasheet.
     Collision: capsules and boxes that cover the real links (class "panda_collision": contype 2, conaffinity 1,
     so the arm touches the scene but not itself).
     End effector: site `ee` at the fingertip centre (0.1034 m past the flange), +x = approach (link7 z),
     +y = finger closing axis, +z = x × y.
     Gripper: two sliding fingers (0..0.04 m each, kept equal by an equality), one position actuator `gripper`
     on the tendon `opening` = finger_joint1 + finger_joint2 (0..0.08 m).

     This file loads on its own (one arm, base at the origin, no name prefix). robot::compose_mjcf() places
     one or more copies of it in a scene, each with a name prefix and a base pose (src/robot/mjcf.hpp).
     Angles are radians; the scene must not set compiler angle="degree". -->
<mujoco model="panda">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicit"/>

  <default>
    <default class="panda">
      <joint type="hinge" axis="0 0 1" armature="0.1" damping="1"/>
      <general dyntype="none" gaintype="fixed" biastype="affine"/>
      <default class="panda_visual">
        <geom contype="0" conaffinity="0" group="2" rgba="0.95 0.95 0.95 1"/>
      </default>
      <default class="panda_collision">
        <geom contype="2" conaffinity="1" group="3" condim="3" rgba="0.9 0.9 0.9 1"/>
      </default>
      <default class="panda_finger">
        <joint type="slide" axis="0 1 0" range="0 0.04" armature="0.01" damping="5"/>
        <geom contype="2" conaffinity="1" condim="4" friction="1.5 0.05 0.001" solref="0.005 1" rgba="0.2 0.2 0.2 1"/>
      </default>
      <site group="4" rgba="1 0 0 0.5" size="0.005"/>
    </default>
  </default>

  <worldbody>
    <body name="link0" childclass="panda">
      <inertial pos="-0.041018 -0.00014 0.049974" mass="0.629769"
                fullinertia="0.00315 0.00388 0.004285 8.2904e-07 0.00015 8.2299e-06"/>
      <geom name="link0_c0" class="panda_collision" type="cylinder" size="0.08 0.07" pos="0 0 0.07"/>
      <geom name="link0_c1" class="panda_collision" type="box" size="0.06 0.05 0.045" pos="-0.09 0 0.045"/>
      <body name="link1" pos="0 0 0.333">
        <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684"
                  fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
        <joint name="joint1" range="-2.8973 2.8973"/>
        <geom name="link1_c0" class="panda_collision" type="capsule" size="0.06" fromto="0 0 -0.19 0 0 -0.06"/>
        <geom name="link1_c1" class="panda_collision" type="capsule" size="0.06" fromto="0 -0.07 0 0 0.05 0"/>
        <body name="link2" quat="0.70710678118654757 -0.70710678118654757 0 0">
          <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926"
                    fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom name="link2_c0" class="panda_collision" type="capsule" size="0.06" fromto="0 0 -0.06 0 0 0.06"/>
          <geom name="link2_c1" class="panda_collision" type="capsule" size="0.06" fromto="0 0 0 0 -0.2 0"/>
          <body name="link3" pos="0 -0.316 0" quat="0.70710678118654757 0.70710678118654757 0 0">
            <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604"
                      fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
            <joint name="joint3" range="-2.8973 2.8973"/>
            <geom name="link3_c0" class="panda_collision" type="capsule" size="0.06" fromto="0 0 -0.12 0 0 0"/>
            <geom name="link3_c1" class="panda_collision" type="capsule" size="0.055" fromto="0.0825 0.06 0 0.0825 -0.06 0"/>
            <geom name="link3_c2" class="panda_collision" type="capsule" size="0.055" fromto="0 0 0 0.0825 0 0"/>
            <body name="link4" pos="0.0825 0 0" quat="0.70710678118654757 0.70710678118654757 0 0">
              <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895"
                        fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom name="link4_c0" class="panda_collision" type="capsule" size="0.055" fromto="0 0 -0.055 0 0 0.055"/>
              <geom name="link4_c1" class="panda_collision" type="capsule" size="0.055" fromto="0 0 0 -0.0825 0.12 0"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="0.70710678118654757 -0.70710678118654757 0 0">
                <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946"
                          fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
                <joint name="joint5" range="-2.8973 2.8973"/>
                <geom name="link5_c0" class="panda_collision" type="capsule" size="0.055" fromto="0 0 -0.26 0 0 -0.11"/>
                <geom name="link5_c1" class="panda_collision" type="capsule" size="0.045" fromto="0 0.08 -0.11 0 0.08 -0.02"/>
                <geom name="link5_c2" class="panda_collision" type="capsule" size="0.06" fromto="0 0 -0.08 0 0 0.03"/>
                <body name="link6" quat="0.70710678118654757 0.70710678118654757 0 0">
                  <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555"
                            fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <geom name="link6_c0" class="panda_collision" type="capsule" size="0.05" fromto="0 0 -0.04 0 0 0.04"/>
                  <geom name="link6_c1" class="panda_collision" type="capsule" size="0.05" fromto="0 0 0 0.088 0 0"/>
                  <body name="link7" pos="0.088 0 0" quat="0.70710678118654757 0.70710678118654757 0 0">
                    <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522"
                              fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
                    <joint name="joint7" range="-2.8973 2.8973"/>
                    <geom name="link7_c0" class="panda_collision" type="capsule" size="0.045" fromto="0 0 -0.03 0 0 0.08"/>
                    <geom name="link7_c1" class="panda_collision" type="capsule" size="0.03" fromto="0.04 0.04 0.06 0.06 0.06 0.06"/>
                    <site name="flange" pos="0 0 0.107"/>
                    <site name="ee" pos="0 0 0.2104"
                          quat="0.65328148243818829 -0.27059805007309845 -0.65328148243818829 -0.27059805007309845"/>
                    <body name="hand" pos="0 0 0.107" quat="0.92387953251128674 0 0 -0.38268343236508978">
                      <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                      <geom name="hand_c0" class="panda_collision" type="cylinder" size="0.04 0.01" pos="0 0 0.01"/>
                      <geom name="hand_c1" class="panda_collision" type="box" size="0.025 0.1 0.022" pos="0 0 0.042"/>
                      <body name="finger1" pos="0 0 0.0584">
                        <inertial pos="0 0.01 0.025" mass="0.015" diaginertia="2.375e-06 2.375e-06 7.5e-07"/>
                        <joint name="finger_joint1" class="panda_finger"/>
                        <geom name="finger1_c0" class="panda_finger" type="box" size="0.01 0.01 0.0225" pos="0 0.01 0.0225"/>
                      </body>
                      <body name="finger2" pos="0 0 0.0584" quat="0 0 0 1">
                        <inertial pos="0 0.01 0.025" mass="0.015" diaginertia="2.375e-06 2.375e-06 7.5e-07"/>
                        <joint name="finger_joint2" class="panda_finger"/>
                        <geom name="finger2_c0" class="panda_finger" type="box" size="0.01 0.01 0.0225" pos="0 0.01 0.0225"/>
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

  <tendon>
    <fixed name="opening" range="0 0.08">
      <joint joint="finger_joint1" coef="1"/>
      <joint joint="finger_joint2" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="finger_coupling" joint1="finger_joint1" joint2="finger_joint2" solref="0.005 1"/>
  </equality>

  <!-- Joint position servos: force = kp (target - q) - kv qdot, clipped to the joint's rated torque (Nm). -->
  <actuator>
    <general name="actuator1" class="panda" joint="joint1" ctrlrange="-2.8973 2.8973" gainprm="4500" biasprm="0 -4500 -450" forcerange="-87 87"/>
    <general name="actuator2" class="panda" joint="joint2" ctrlrange="-1.7628 1.7628" gainprm="4500" biasprm="0 -4500 -450" forcerange="-87 87"/>
    <general name="actuator3" class="panda" joint="joint3" ctrlrange="-2.8973 2.8973" gainprm="3500" biasprm="0 -3500 -350" forcerange="-87 87"/>
    <general name="actuator4" class="panda" joint="joint4" ctrlrange="-3.0718 -0.0698" gainprm="3500" biasprm="0 -3500 -350" forcerange="-87 87"/>
    <general name="actuator5" class="panda" joint="joint5" ctrlrange="-2.8973 2.8973" gainprm="2000" biasprm="0 -2000 -200" forcerange="-12 12"/>
    <general name="actuator6" class="panda" joint="joint6" ctrlrange="-0.0175 3.7525" gainprm="2000" biasprm="0 -2000 -200" forcerange="-12 12"/>
    <general name="actuator7" class="panda" joint="joint7" ctrlrange="-2.8973 2.8973" gainprm="2000" biasprm="0 -2000 -200" forcerange="-12 12"/>
    <!-- gripper: target opening (m); Franka hand continuous force 70 N -->
    <general name="gripper" class="panda" tendon="opening" ctrlrange="0 0.08" gainprm="1000" biasprm="0 -1000 -50" forcerange="-70 70"/>
  </actuator>

  <custom>
    <numeric name="velocity_limit" data="2.175 2.175 2.175 2.175 2.61 2.61 2.61"/>
  </custom>
</mujoco>
