<mujoco model="half_car_front_reference">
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
    <body name="u1_road" pos="1.2 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u1_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_front"/>
    </body>
    <body name="u2_road" pos="-1.5 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u2_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_rear"/>
    </body>
    <body name="front_axle" pos="1.2 0 0.3">
      <inertial pos="0 0 0" mass="40" diaginertia="1 1 1"/>
      <joint name="front_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_front"/>
    </body>
    <body name="rear_axle" pos="-1.5 0 0.3">
      <inertial pos="0 0 0" mass="45" diaginertia="1 1 1"/>
      <joint name="rear_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_rear"/>
    </body>
    <body name="body" pos="1.2 0 0.9">
      <inertial pos="-1.2 0 0" mass="650" diaginertia="1100 1100 1100"/>
      <joint name="body_heave" type="slide"/>
      <joint name="body_pitch" axis="0 1 0"/>
      <geom size="1.65 0.4 0.1" pos="-1.35 0 0" type="box" rgba="0.2 0.4 0.8 0.5"/>
      <site name="body_front"/>
      <site name="body_rear" pos="-2.7 0 0"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="tyre_front" stiffness="200000" damping="150" rgba="0.9 0.5 0.1 1" springlength="0.319674">
      <site site="road_front"/>
      <site site="hub_front"/>
    </spatial>
    <spatial name="tyre_rear" stiffness="200000" damping="150" rgba="0.9 0.5 0.1 1" springlength="0.316377">
      <site site="road_rear"/>
      <site site="hub_rear"/>
    </spatial>
    <spatial name="suspension_front" stiffness="22000" damping="1800" rgba="0.9 0.5 0.1 1" springlength="0.761023">
      <site site="hub_front"/>
      <site site="body_front"/>
    </spatial>
    <spatial name="suspension_rear" stiffness="25000" damping="2000" rgba="0.9 0.5 0.1 1" springlength="0.71336">
      <site site="hub_rear"/>
      <site site="body_rear"/>
    </spatial>
  </tendon>

  <actuator>
    <general name="u1_drive" joint="u1_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
    <general name="u2_drive" joint="u2_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
  </actuator>
</mujoco>
