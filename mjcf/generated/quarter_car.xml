<mujoco model="quarter_car">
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
    <body name="u1_road" gravcomp="1">
      <inertial pos="0 0 0" mass="100000000" diaginertia="100000000 100000000 100000000"/>
      <joint name="u1_z" type="slide"/>
      <geom size="0.4 0.25 0.05" pos="0 0 -0.05" type="box" rgba="0.3 0.3 0.3 1"/>
      <site name="road"/>
    </body>
    <body name="wheel" pos="0 0 0.3">
      <inertial pos="0 0 0" mass="40" diaginertia="1 1 1"/>
      <joint name="wheel_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub"/>
    </body>
    <body name="body" pos="0 0 0.9">
      <inertial pos="0 0 0" mass="325" diaginertia="1 1 1"/>
      <joint name="body_heave" type="slide"/>
      <geom size="0.25 0.1" quat="0.707107 -0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 0.4"/>
      <site name="seat"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="tyre" stiffness="200000" damping="150" rgba="0.9 0.5 0.1 1" springlength="0.317903">
      <site site="road"/>
      <site site="hub"/>
    </spatial>
    <spatial name="suspension" stiffness="22000" damping="1800" rgba="0.9 0.5 0.1 1" springlength="0.74492">
      <site site="hub"/>
      <site site="seat"/>
    </spatial>
  </tendon>

  <actuator>
    <general name="u1_drive" joint="u1_z" ctrllimited="false" actlimited="false" dyntype="integrator" gainprm="100000000"/>
  </actuator>
</mujoco>
