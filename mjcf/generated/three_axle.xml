<mujoco model="three_axle">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="RK4"/>

  <statistic center="0 0 0.4"/>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site size="0.03 0.03 0.03"/>

    <tendon width="0.03"/>
  </default>

  <worldbody>
    <light pos="0 -3 4" dir="0 0.707107 -0.707107"/>
    <body name="u1_road" pos="3.2 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u1_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_front_axle"/>
    </body>
    <body name="u2_road" pos="-1.1 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u2_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_mid_axle"/>
    </body>
    <body name="u3_road" pos="-2.45 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u3_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_rear_axle"/>
    </body>
    <body name="front_axle" pos="3.2 0 0.3">
      <inertial pos="0 0 0" mass="400" diaginertia="1 1 1"/>
      <joint name="front_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_front_axle"/>
    </body>
    <body name="mid_axle" pos="-1.1 0 0.3">
      <inertial pos="0 0 0" mass="550" diaginertia="1 1 1"/>
      <joint name="mid_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_mid_axle"/>
    </body>
    <body name="rear_axle" pos="-2.45 0 0.3">
      <inertial pos="0 0 0" mass="550" diaginertia="1 1 1"/>
      <joint name="rear_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_rear_axle"/>
    </body>
    <body name="body" pos="0 0 0.9">
      <inertial pos="0 0 0" mass="11500" diaginertia="60000 60000 60000"/>
      <joint name="body_heave" type="slide"/>
      <joint name="body_pitch" axis="0 1 0"/>
      <geom size="3.125 0.4 0.1" pos="0.375 0 0" type="box" rgba="0.2 0.4 0.8 0.5"/>
      <site name="body_front_axle" pos="3.2 0 0"/>
      <site name="body_mid_axle" pos="-1.1 0 0"/>
      <site name="body_rear_axle" pos="-2.45 0 0"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="tyre_front_axle" stiffness="900000" damping="1500" rgba="0.9 0.5 0.1 1" springlength="0.347862">
      <site site="road_front_axle"/>
      <site site="hub_front_axle"/>
    </spatial>
    <spatial name="suspension_front_axle" stiffness="300000" damping="15000" rgba="0.9 0.5 0.1 1" springlength="0.730507">
      <site site="hub_front_axle"/>
      <site site="body_front_axle"/>
    </spatial>
    <spatial name="tyre_mid_axle" stiffness="1600000" damping="2500" rgba="0.9 0.5 0.1 1" springlength="0.328922">
      <site site="road_mid_axle"/>
      <site site="hub_mid_axle"/>
    </spatial>
    <spatial name="suspension_mid_axle" stiffness="500000" damping="20000" rgba="0.9 0.5 0.1 1" springlength="0.681759">
      <site site="hub_mid_axle"/>
      <site site="body_mid_axle"/>
    </spatial>
    <spatial name="tyre_rear_axle" stiffness="1600000" damping="2500" rgba="0.9 0.5 0.1 1" springlength="0.323862">
      <site site="road_rear_axle"/>
      <site site="hub_rear_axle"/>
    </spatial>
    <spatial name="suspension_rear_axle" stiffness="500000" damping="20000" rgba="0.9 0.5 0.1 1" springlength="0.665567">
      <site site="hub_rear_axle"/>
      <site site="body_rear_axle"/>
    </spatial>
  </tendon>

  <actuator>
    <general name="u1_drive" joint="u1_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
    <general name="u2_drive" joint="u2_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
    <general name="u3_drive" joint="u3_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
  </actuator>
</mujoco>
