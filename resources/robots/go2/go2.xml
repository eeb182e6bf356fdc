<!--
  Unitree Go2 quadruped for legged_traverse.
  Written from the parameters in shared/go2_facts.md (Unitree's published kinematic/inertial/actuator data).
  Collision primitives only (no meshes).  No floor / lights here: the scene builder loads this file with
  mujoco.MjSpec.from_file and adds the floor, terrain, obstacles and sensors.  scene_flat.xml includes this
  file and adds a plane + light for the viewer and tests.

  Kinematic-tree / dof / actuator order: legs FL, FR, RL, RR; per leg hip (abduction), thigh, calf (knee).
    qpos = [base xyz(3), base quat wxyz(4), FL_hip, FL_thigh, FL_calf, FR_..., RL_..., RR_...]
    actuator i drives dof i+6 (and qpos i+7).
  NOTE: this differs from the Unitree SDK motor order (FR, FL, RR, RL); remap when talking to hardware.

  Collision filtering (contype/conaffinity, contact if (t1 & a2) || (t2 & a1)):
    robot geoms: contype=1 conaffinity=0  -> robot-robot pairs never collide (0 & 1 both ways);
    world geoms (floor, terrain, obstacle geoms, e.g. on mocap bodies) must have conaffinity bit 1 set,
    e.g. the MuJoCo default contype=1 conaffinity=1 -> robot-world contacts are generated.
    Parent-child filtering (filterparent) is MuJoCo's default and stays enabled.

  Foot: its own welded body (no joint) so per-body contact sensors can tell foot from calf contacts.
  Its mass is part of the calf inertial (per the facts), so the foot geom has mass="0" and the foot body
  has zero mass (allowed by MuJoCo for a body without dofs).  Total mass = 6.921 + 4*(0.678+1.152+0.241352)
  = 15.2064 kg.
-->
<mujoco model="go2">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.005" cone="pyramidal" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <default>
    <default class="go2">
      <geom friction="0.6" contype="1" conaffinity="0"/>
      <!-- Passive damping is small (0.1, not the 2 used with pure torque motors) because the PD damping
           comes from the position actuators' kv. -->
      <joint damping="0.1" armature="0.01" frictionloss="0.2"/>
      <!-- PD: force = kp*(ctrl - q) - kv*qdot, clipped to the motor torque limit (forcerange).
           ctrlrange = joint range. These are this file's defaults, not how a given policy is run: a task sets kp,
           kv and ctrllimited from its config (legged_traverse/sim/actuators.py; by default legged_gym's law, the
           target not clamped, only the torque; control.clamp_targets_to_joint_range clamps it), and the shipped
           policies were trained with the clamp. For an exported policy, its policy.json is the authority for how
           it is run (pd_law: the gains and the clamp flag; solver; the episode rules): docs/guides/deploy.md. -->
      <position kp="20" kv="0.5"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-1.0472 1.0472"/>
        <position ctrlrange="-1.0472 1.0472" forcerange="-23.7 23.7"/>
      </default>
      <default class="front_hip">
        <joint axis="0 1 0" range="-1.5708 3.4907"/>
        <position ctrlrange="-1.5708 3.4907" forcerange="-23.7 23.7"/>
      </default>
      <default class="back_hip">
        <joint axis="0 1 0" range="-0.5236 4.5379"/>
        <position ctrlrange="-0.5236 4.5379" forcerange="-23.7 23.7"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-2.7227 -0.83776"/>
        <position ctrlrange="-2.7227 -0.83776" forcerange="-45.43 45.43"/>
      </default>
      <default class="collision">
        <geom material="go2_mat"/>
      </default>
      <!-- priority=1 so the foot friction (0.8) is used against the floor instead of MuJoCo's max() rule.
           condim 3 (sliding friction only) is enough for RL. mass=0: foot mass is part of the calf. -->
      <default class="foot">
        <geom type="sphere" size="0.022" friction="0.8 0.02 0.01" condim="3" priority="1" mass="0"
              material="foot_mat"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="go2_mat" rgba="0.2 0.2 0.2 1"/>
    <material name="foot_mat" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <body name="base" pos="0 0 0.445" childclass="go2">
      <freejoint name="floating_base"/>
      <inertial pos="0.021112 0 -0.005366" quat="-0.000543471 0.713435 -0.00173769 0.700719" mass="6.921"
                diaginertia="0.107027 0.0980771 0.0244531"/>
      <site name="imu" pos="-0.02557 0 0.04232"/>
      <geom name="base_trunk" class="collision" type="box" size="0.1881 0.04675 0.057"/>
      <geom name="base_head" class="collision" type="cylinder" size="0.05 0.045" pos="0.285 0 0.01"/>
      <geom name="base_chin" class="collision" type="sphere" size="0.047" pos="0.293 0 -0.06"/>
      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.00194 -0.000105" quat="0.497014 0.499245 0.505462 0.498237" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FL_hip_joint" class="abduction"/>
        <geom name="FL_hip_geom" class="collision" type="cylinder" size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FL_thigh_joint" class="front_hip"/>
          <geom name="FL_thigh_geom" class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FL_calf_joint" class="knee"/>
            <geom name="FL_calf_upper" class="collision" type="cylinder" size="0.013 0.06" pos="0.008 0 -0.06" quat="0.9945 0 -0.105 0"/>
            <geom name="FL_calf_lower" class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <body name="FL_foot" pos="-0.002 0 -0.213">
              <geom name="FL_foot_geom" class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.00194 -0.000105" quat="0.498237 0.505462 0.499245 0.497014" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FR_hip_joint" class="abduction"/>
        <geom name="FR_hip_geom" class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FR_thigh_joint" class="front_hip"/>
          <geom name="FR_thigh_geom" class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FR_calf_joint" class="knee"/>
            <geom name="FR_calf_upper" class="collision" type="cylinder" size="0.013 0.06" pos="0.008 0 -0.06" quat="0.9945 0 -0.105 0"/>
            <geom name="FR_calf_lower" class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <body name="FR_foot" pos="-0.002 0 -0.213">
              <geom name="FR_foot_geom" class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.00194 -0.000105" quat="0.505462 0.498237 0.497014 0.499245" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RL_hip_joint" class="abduction"/>
        <geom name="RL_hip_geom" class="collision" type="cylinder" size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RL_thigh_joint" class="back_hip"/>
          <geom name="RL_thigh_geom" class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RL_calf_joint" class="knee"/>
            <geom name="RL_calf_upper" class="collision" type="cylinder" size="0.013 0.06" pos="0.008 0 -0.06" quat="0.9945 0 -0.105 0"/>
            <geom name="RL_calf_lower" class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <body name="RL_foot" pos="-0.002 0 -0.213">
              <geom name="RL_foot_geom" class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.00194 -0.000105" quat="0.499245 0.497014 0.498237 0.505462" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RR_hip_joint" class="abduction"/>
        <geom name="RR_hip_geom" class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RR_thigh_joint" class="back_hip"/>
          <geom name="RR_thigh_geom" class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RR_calf_joint" class="knee"/>
            <geom name="RR_calf_upper" class="collision" type="cylinder" size="0.013 0.06" pos="0.008 0 -0.06" quat="0.9945 0 -0.105 0"/>
            <geom name="RR_calf_lower" class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <body name="RR_foot" pos="-0.002 0 -0.213">
              <geom name="RR_foot_geom" class="foot"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FL_hip" joint="FL_hip_joint" class="abduction"/>
    <position name="FL_thigh" joint="FL_thigh_joint" class="front_hip"/>
    <position name="FL_calf" joint="FL_calf_joint" class="knee"/>
    <position name="FR_hip" joint="FR_hip_joint" class="abduction"/>
    <position name="FR_thigh" joint="FR_thigh_joint" class="front_hip"/>
    <position name="FR_calf" joint="FR_calf_joint" class="knee"/>
    <position name="RL_hip" joint="RL_hip_joint" class="abduction"/>
    <position name="RL_thigh" joint="RL_thigh_joint" class="back_hip"/>
    <position name="RL_calf" joint="RL_calf_joint" class="knee"/>
    <position name="RR_hip" joint="RR_hip_joint" class="abduction"/>
    <position name="RR_thigh" joint="RR_thigh_joint" class="back_hip"/>
    <position name="RR_calf" joint="RR_calf_joint" class="knee"/>
  </actuator>

  <keyframe>
    <!-- Base height 0.288 (not the 0.27 quoted for other models): forward kinematics of (0, 0.9, -1.8) puts the
         foot-sphere bottoms 0.2884 m below the base origin, so at 0.288 the feet just touch the floor
         (0.4 mm penetration) and the robot starts in contact without dropping or popping. -->
    <key name="home"
         qpos="0 0 0.288 1 0 0 0  0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8"
         ctrl="0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8"/>
  </keyframe>
</mujoco>
