<?xml version="1.0"?>
<!--
  jsblin-alphadot: a small twin jet written for jsblin's tests (not a real aircraft).

  Features it carries, each a quantity one zero-dt pass reads from the pass before
  (see jsblin/carryover.py):
  - CL with an alpha-dot term (aero/coefficient/CLadot): alpha-dot comes from the
    previous pass's w-dot, which comes from CL: a loop, so f(x, u) is the fixed point
    of the passes (the implicit model E xdot = A x + B u);
  - Cm with an alpha-dot term (Cmadot) and induced drag from aero/cl-squared, as the 737;
  - an FCS element that reads accelerations/n-pilot-z-norm ("G Feedback": a pure gain
    from the pilot-station normal load factor into the elevator, as a g-command loop);
    the property fcs/g-feedback-gain (default 0.2) scales it, 0 turns it off.
  - aero/jsblin/cladot-on (default 1) scales CLadot, 0 turns it off.
  Two CFM56 engines of the wheel's engine/ folder with direct thrusters; the mass
  properties and geometry are those of a small airliner (60000 lb, 900 ft^2).
-->
<fdm_config name="jsblin-alphadot" version="2.0" release="ALPHA">
  <fileheader>
    <author>jsblin</author>
    <description>Test aircraft: alpha-dot in CL and Cm, g feedback in the FCS</description>
  </fileheader>

  <metrics>
    <wingarea unit="FT2"> 900.0 </wingarea>
    <wingspan unit="FT"> 90.0 </wingspan>
    <chord unit="FT"> 10.0 </chord>
    <htailarea unit="FT2"> 250.0 </htailarea>
    <htailarm unit="FT"> 40.0 </htailarm>
    <vtailarea unit="FT2"> 200.0 </vtailarea>
    <vtailarm unit="FT"> 40.0 </vtailarm>
    <location name="AERORP" unit="IN"> <x> 400 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="IN"> <x> 100 </x> <y> 0 </y> <z> 40 </z> </location>
    <location name="VRP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance>
    <ixx unit="SLUG*FT2"> 300000 </ixx>
    <iyy unit="SLUG*FT2"> 500000 </iyy>
    <izz unit="SLUG*FT2"> 750000 </izz>
    <ixz unit="SLUG*FT2"> 0 </ixz>
    <emptywt unit="LBS"> 55000 </emptywt>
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
    <engine file="CFM56">
      <feed> 0 </feed>
      <thruster file="direct">
        <location unit="IN"> <x> 380 </x> <y> -150 </y> <z> -20 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
      </thruster>
    </engine>
    <engine file="CFM56">
      <feed> 0 </feed>
      <thruster file="direct">
        <location unit="IN"> <x> 380 </x> <y> 150 </y> <z> -20 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
      </thruster>
    </engine>
    <tank type="FUEL">
      <location unit="IN"> <x> 390 </x> <y> 0 </y> <z> 0 </z> </location>
      <capacity unit="LBS"> 10000 </capacity>
      <contents unit="LBS"> 5000 </contents>
    </tank>
  </propulsion>

  <flight_control name="FCS">
    <property value="0.2">fcs/g-feedback-gain</property>
    <channel name="Pitch">
      <summer name="G Error">
        <!-- n-pilot-z-norm is -1 in level flight (body z points down) -->
        <input>accelerations/n-pilot-z-norm</input>
        <bias> 1.0 </bias>
      </summer>
      <fcs_function name="G Feedback">
        <function>
          <product>
            <property>fcs/g-error</property>
            <property>fcs/g-feedback-gain</property>
          </product>
        </function>
      </fcs_function>
      <summer name="Pitch Trim Sum">
        <input>fcs/elevator-cmd-norm</input>
        <input>fcs/g-feedback</input>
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
    <property value="1">aero/jsblin/cladot-on</property>
    <axis name="LIFT">
      <function name="aero/coefficient/CLalpha">
        <description>Lift due to alpha (CL0 0.2, 4.5 per rad)</description>
        <product>
          <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <sum> <value> 0.2 </value> <product> <value> 4.5 </value> <property>aero/alpha-rad</property> </product> </sum>
        </product>
      </function>
      <function name="aero/coefficient/CLadot">
        <description>Lift due to alpha-dot (2.0 per rad, times c/2V)</description>
        <product>
          <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
          <property>aero/alphadot-rad_sec</property> <property>aero/ci2vel</property>
          <property>aero/jsblin/cladot-on</property> <value> 2.0 </value>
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
      <function name="aero/coefficient/Cmadot">
        <description>Pitch due to alpha-dot</description>
        <product> <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/cbarw-ft</property>
          <property>aero/ci2vel</property> <property>aero/alphadot-rad_sec</property> <value> -5.0 </value> </product>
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
