<?xml version="1.0"?>
<!--
  jsblin-piston: a small test aircraft of the jsblin project (not a real airplane): the
  jsblin-turboprop airframe scaled to a light single (2600 lb, 174 ft^2) with the wheel's
  c182 engine and propeller (engine/engIO540AB1A5, a 230 hp FGPiston, and engine/prop_81in2v,
  a constant-speed FGPropeller, 900..2400 rpm, 17..31.8 deg of pitch), on the nose.

  Feature it carries: a piston engine that only runs once started. JSBSim loads it stopped
  (mixture and magnetos off); FGPropulsion::InitRunning starts it and its steady-state solve
  (0.5-s steps, in which the governor swings the pitch between its stops) decides whether it
  keeps running. Started at JSBSim's load state (standing still, before any pass has computed
  the air data) the engine stalls there, as the wheel's c182's, c310's and Boeing314's did:
  the same thrust at every throttle. Started in flight at the condition, with FlightGear's
  full-rich mixture and both magnetos, it runs (5000 ft, 100 kt CAS).
-->
<fdm_config name="jsblin-piston" version="2.0" release="ALPHA">
  <fileheader>
    <author>jsblin</author>
    <description>Test aircraft: light single, the c182 engine and propeller</description>
  </fileheader>
  <metrics>
    <wingarea unit="FT2"> 174.0 </wingarea>
    <wingspan unit="FT"> 36.0 </wingspan>
    <chord unit="FT"> 4.9 </chord>
    <htailarea unit="FT2"> 100.0 </htailarea>
    <htailarm unit="FT"> 25.0 </htailarm>
    <vtailarea unit="FT2"> 60.0 </vtailarea>
    <vtailarm unit="FT"> 25.0 </vtailarm>
    <location name="AERORP" unit="IN"> <x> 400 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="IN"> <x> 100 </x> <y> 0 </y> <z> 40 </z> </location>
    <location name="VRP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance>
    <ixx unit="SLUG*FT2"> 950 </ixx>
    <iyy unit="SLUG*FT2"> 1350 </iyy>
    <izz unit="SLUG*FT2"> 2000 </izz>
    <ixz unit="SLUG*FT2"> 0 </ixz>
    <emptywt unit="LBS"> 2400 </emptywt>
    <location name="CG" unit="IN"> <x> 390 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>

  <ground_reactions>
    <contact name="Nose Gear" type="BOGEY">
      <location unit="IN"> <x> 100 </x> <y> 0 </y> <z> -80 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 60000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 3000 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer> <brake_group> NONE </brake_group> <retractable> 0 </retractable>
    </contact>
    <contact name="Left Main Gear" type="BOGEY">
      <location unit="IN"> <x> 420 </x> <y> -100 </y> <z> -80 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 150000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 8000 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer> <brake_group> LEFT </brake_group> <retractable> 0 </retractable>
    </contact>
    <contact name="Right Main Gear" type="BOGEY">
      <location unit="IN"> <x> 420 </x> <y> 100 </y> <z> -80 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 150000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 8000 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer> <brake_group> RIGHT </brake_group> <retractable> 0 </retractable>
    </contact>
  </ground_reactions>

  <propulsion>
    <engine file="engIO540AB1A5">
      <feed> 0 </feed>
      <thruster file="prop_81in2v">
        <location unit="IN"> <x> 100 </x> <y> 0 </y> <z> 0 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
        <sense> 1 </sense>
      </thruster>
    </engine>
    <tank type="FUEL">
      <location unit="IN"> <x> 390 </x> <y> 0 </y> <z> 0 </z> </location>
      <capacity unit="LBS"> 300 </capacity>
      <contents unit="LBS"> 200 </contents>
    </tank>
  </propulsion>

  <flight_control name="FCS">
    <channel name="Pitch">
      <summer name="Pitch Trim Sum">
        <input>fcs/elevator-cmd-norm</input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="Elevator Control">
        <input>fcs/pitch-trim-sum</input>
        <range> <min> -0.35 </min> <max> 0.35 </max> </range>
        <output>fcs/elevator-pos-rad</output>
      </aerosurface_scale>
    </channel>
    <channel name="Roll">
      <aerosurface_scale name="Aileron Control">
        <input>fcs/aileron-cmd-norm</input>
        <range> <min> -0.35 </min> <max> 0.35 </max> </range>
        <output>fcs/left-aileron-pos-rad</output>
      </aerosurface_scale>
    </channel>
    <channel name="Yaw">
      <aerosurface_scale name="Rudder Control">
        <input>fcs/rudder-cmd-norm</input>
        <range> <min> -0.35 </min> <max> 0.35 </max> </range>
        <output>fcs/rudder-pos-rad</output>
      </aerosurface_scale>
    </channel>
  </flight_control>

  <aerodynamics>
    <axis name="LIFT">
      <function name="aero/coefficient/CLalpha">
        <description>Lift due to alpha (CL0 0.2, 4.5 per rad)</description>
        <product>
          <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <sum> <value> 0.2 </value> <product> <value> 4.5 </value> <property>aero/alpha-rad</property> </product> </sum>
        </product>
      </function>
      <function name="aero/coefficient/CLq">
        <description>Lift due to pitch rate</description>
        <product>
          <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <property>velocities/q-aero-rad_sec</property> <property>aero/ci2vel</property> <value> 4.0 </value>
        </product>
      </function>
      <function name="aero/coefficient/CLde">
        <description>Lift due to elevator</description>
        <product>
          <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <property>fcs/elevator-pos-rad</property> <value> 0.4 </value>
        </product>
      </function>
    </axis>
    <axis name="DRAG">
      <function name="aero/coefficient/CD0">
        <description>Drag at zero lift</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <value> 0.02 </value> </product>
      </function>
      <function name="aero/coefficient/CDi">
        <description>Induced drag from the previous pass's lift (aero/cl-squared)</description>
        <product>
          <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <property>aero/cl-squared</property> <value> 0.045 </value>
        </product>
      </function>
    </axis>
    <axis name="SIDE">
      <function name="aero/coefficient/CYb">
        <description>Side force due to beta</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <property>aero/beta-rad</property> <value> -0.8 </value> </product>
      </function>
    </axis>
    <axis name="ROLL">
      <function name="aero/coefficient/Clb">
        <description>Roll due to beta</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>aero/beta-rad</property> <value> -0.1 </value> </product>
      </function>
      <function name="aero/coefficient/Clp">
        <description>Roll damping</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property> <property>velocities/p-aero-rad_sec</property> <value> -0.45 </value> </product>
      </function>
      <function name="aero/coefficient/Clr">
        <description>Roll due to yaw rate</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property> <property>velocities/r-aero-rad_sec</property> <value> 0.12 </value> </product>
      </function>
      <function name="aero/coefficient/Clda">
        <description>Roll due to aileron</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>fcs/left-aileron-pos-rad</property> <value> 0.12 </value> </product>
      </function>
    </axis>
    <axis name="PITCH">
      <function name="aero/coefficient/Cmalpha">
        <description>Pitch due to alpha</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/cbarw-ft</property>
          <property>aero/alpha-rad</property> <value> -0.7 </value> </product>
      </function>
      <function name="aero/coefficient/Cmq">
        <description>Pitch damping</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/cbarw-ft</property>
          <property>aero/ci2vel</property> <property>velocities/q-aero-rad_sec</property> <value> -14.0 </value> </product>
      </function>
      <function name="aero/coefficient/Cmde">
        <description>Pitch due to elevator</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/cbarw-ft</property>
          <property>fcs/elevator-pos-rad</property> <value> -1.2 </value> </product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/coefficient/Cnb">
        <description>Yaw due to beta</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>aero/beta-rad</property> <value> 0.12 </value> </product>
      </function>
      <function name="aero/coefficient/Cnr">
        <description>Yaw damping</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property> <property>velocities/r-aero-rad_sec</property> <value> -0.15 </value> </product>
      </function>
      <function name="aero/coefficient/Cndr">
        <description>Yaw due to rudder</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property>
          <property>fcs/rudder-pos-rad</property> <value> -0.08 </value> </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
