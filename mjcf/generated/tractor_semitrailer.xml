<mujoco model="tractor_semitrailer">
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
    <body name="u1_road" pos="1.3 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u1_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_1"/>
    </body>
    <body name="u2_road" pos="-2.3 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u2_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_2"/>
    </body>
    <body name="u3_road" pos="-9.7 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u3_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_3"/>
    </body>
    <body name="u4_road" pos="-11 0 0" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u4_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road_4"/>
    </body>
    <body name="front_axle" pos="1.3 0 0.3">
      <inertial pos="0 0 0" mass="450" diaginertia="1 1 1"/>
      <joint name="front_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_1"/>
    </body>
    <body name="drive_axle" pos="-2.3 0 0.3">
      <inertial pos="0 0 0" mass="650" diaginertia="1 1 1"/>
      <joint name="drive_axle_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_2"/>
    </body>
    <body name="trailer_axle_1" pos="-9.7 0 0.3">
      <inertial pos="0 0 0" mass="400" diaginertia="1 1 1"/>
      <joint name="trailer_axle_1_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_3"/>
    </body>
    <body name="trailer_axle_2" pos="-11 0 0.3">
      <inertial pos="0 0 0" mass="400" diaginertia="1 1 1"/>
      <joint name="trailer_axle_2_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_4"/>
    </body>
    <body name="tractor" pos="0 0 0.9">
      <inertial pos="0 0 0" mass="3000" diaginertia="9000 9000 9000"/>
      <joint name="tractor_heave" type="slide"/>
      <joint name="tractor_pitch" axis="0 1 0"/>
      <geom size="2.1 0.4 0.1" pos="-0.5 0 0" type="box" rgba="0.2 0.4 0.8 0.5"/>
      <site name="tractor_front" pos="1.3 0 0"/>
      <site name="tractor_rear" pos="-2.3 0 0"/>
      <site name="fifth_wheel" pos="-2 0 0"/>
      <site name="seat" pos="0.9 0 0"/>
    </body>
    <body name="semitrailer" pos="-7.5 0 1.1">
      <inertial pos="0 0 0" mass="12000" diaginertia="150000 150000 150000"/>
      <joint name="semitrailer_heave" type="slide"/>
      <joint name="semitrailer_pitch" axis="0 1 0"/>
      <geom size="4.8 0.4 0.1" pos="1 0 0" type="box" rgba="0.2 0.4 0.8 0.5"/>
      <site name="king_pin" pos="5.5 0 0"/>
      <site name="trailer_1" pos="-2.2 0 0"/>
      <site name="trailer_2" pos="-3.5 0 0"/>
    </body>
    <body name="driver" pos="0.9 0 1.5">
      <inertial pos="0 0 0" mass="75" diaginertia="1 1 1"/>
      <joint name="driver_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="driver_hip"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="tyre_1" stiffness="900000" damping="1000" rgba="0.9 0.5 0.1 1" springlength="0.330246">
      <site site="road_1"/>
      <site site="hub_1"/>
    </spatial>
    <spatial name="tyre_2" stiffness="1800000" damping="2000" rgba="0.9 0.5 0.1 1" springlength="0.329969">
      <site site="road_2"/>
      <site site="hub_2"/>
    </spatial>
    <spatial name="tyre_3" stiffness="900000" damping="1000" rgba="0.9 0.5 0.1 1" springlength="0.347214">
      <site site="road_3"/>
      <site site="hub_3"/>
    </spatial>
    <spatial name="tyre_4" stiffness="900000" damping="1000" rgba="0.9 0.5 0.1 1" springlength="0.34763">
      <site site="road_4"/>
      <site site="hub_4"/>
    </spatial>
    <spatial name="suspension_1" stiffness="250000" damping="10000" rgba="0.9 0.5 0.1 1" springlength="0.691229">
      <site site="hub_1"/>
      <site site="tractor_front"/>
    </spatial>
    <spatial name="suspension_2" stiffness="400000" damping="15000" rgba="0.9 0.5 0.1 1" springlength="0.718919">
      <site site="hub_2"/>
      <site site="tractor_rear"/>
    </spatial>
    <spatial name="suspension_3" stiffness="350000" damping="14000" rgba="0.9 0.5 0.1 1" springlength="0.910195">
      <site site="hub_3"/>
      <site site="trailer_1"/>
    </spatial>
    <spatial name="suspension_4" stiffness="350000" damping="14000" rgba="0.9 0.5 0.1 1" springlength="0.911265">
      <site site="hub_4"/>
      <site site="trailer_2"/>
    </spatial>
    <spatial name="fifth_wheel" stiffness="20000000" damping="50000" rgba="0.9 0.5 0.1 1" springlength="0.20201">
      <site site="fifth_wheel"/>
      <site site="king_pin"/>
    </spatial>
    <spatial name="seat_cushion" stiffness="18500" damping="590" rgba="0.9 0.5 0.1 1" springlength="0.63977">
      <site site="seat"/>
      <site site="driver_hip"/>
    </spatial>
  </tendon>

  <actuator>
    <general name="u1_drive" joint="u1_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
    <general name="u2_drive" joint="u2_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
    <general name="u3_drive" joint="u3_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
    <general name="u4_drive" joint="u4_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
  </actuator>
</mujoco>
