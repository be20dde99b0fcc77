<?xml version="1.0"?>
<!--
  jsblin-ratelimit: a small test aircraft of the jsblin project (not a real airplane), written for
  validate's rate-limit finder (issue 12, the f16 and f15 of the wheel). Its rudder command goes
  through a <kinematic> that takes 2 s over the whole travel (1 norm per s): in flight the rudder
  ramps to a doublet's steps, while the zero-dt evaluations of the Jacobian (trim status on) move
  it at once. Otherwise it is jsblin-ratelimit.
-->
<fdm_config name="jsblin-ratelimit" version="2.0" release="ALPHA">
    <fileheader>
        <author> jsblin project </author>
        <description> Test aircraft: a rate-limited rudder (kinematic, 1 norm per s) </description>
    </fileheader>
    <metrics>
        <wingarea unit="FT2"> 300.0 </wingarea>
        <wingspan unit="FT"> 30.0 </wingspan>
        <chord unit="FT"> 11.3 </chord>
        <htailarea unit="FT2"> 64.0 </htailarea>
        <htailarm unit="FT"> 16.0 </htailarm>
        <vtailarea unit="FT2"> 55.0 </vtailarea>
        <vtailarm unit="FT"> 15.0 </vtailarm>
        <location name="AERORP" unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
        <location name="EYEPOINT" unit="IN"> <x> 100 </x> <y> 0 </y> <z> 60 </z> </location>
        <location name="VRP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    </metrics>
    <mass_balance>
        <ixx unit="SLUG*FT2"> 9500 </ixx>
        <iyy unit="SLUG*FT2"> 55000 </iyy>
        <izz unit="SLUG*FT2"> 63000 </izz>
        <ixz unit="SLUG*FT2"> 0 </ixz>
        <emptywt unit="LBS"> 20000 </emptywt>
        <location name="CG" unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
    </mass_balance>
    <ground_reactions>
        <contact name="Nose Gear" type="BOGEY">
            <location unit="IN"> <x> 150 </x> <y> 0 </y> <z> -80 </z> </location>
            <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
            <rolling_friction> 0.02 </rolling_friction>
            <spring_coeff unit="LBS/FT"> 90000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 4000 </damping_coeff>
            <max_steer unit="DEG"> 30 </max_steer> <brake_group> NONE </brake_group> <retractable> 0 </retractable>
        </contact>
        <contact name="Left Main Gear" type="BOGEY">
            <location unit="IN"> <x> 640 </x> <y> -100 </y> <z> -80 </z> </location>
            <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
            <rolling_friction> 0.02 </rolling_friction>
            <spring_coeff unit="LBS/FT"> 120000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 10000 </damping_coeff>
            <max_steer unit="DEG"> 0 </max_steer> <brake_group> LEFT </brake_group> <retractable> 0 </retractable>
        </contact>
        <contact name="Right Main Gear" type="BOGEY">
            <location unit="IN"> <x> 640 </x> <y> 100 </y> <z> -80 </z> </location>
            <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
            <rolling_friction> 0.02 </rolling_friction>
            <spring_coeff unit="LBS/FT"> 120000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 10000 </damping_coeff>
            <max_steer unit="DEG"> 0 </max_steer> <brake_group> RIGHT </brake_group> <retractable> 0 </retractable>
        </contact>
    </ground_reactions>
    <propulsion>
        <engine file="F100-PW-229">
            <feed> 0 </feed>
            <thruster file="direct">
                <location unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
                <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
            </thruster>
        </engine>
        <tank type="FUEL">
            <location unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
            <type> JET-A </type>
            <capacity unit="LBS"> 7000 </capacity>
            <contents unit="LBS"> 5000 </contents>
        </tank>
    </propulsion>
    <flight_control name="jsblin-ratelimit">
        <channel name="Pitch">
            <summer name="fcs/pitch-trim-sum">
                <input> fcs/elevator-cmd-norm </input>
                <input> fcs/pitch-trim-cmd-norm </input>
                <clipto> <min> -1 </min> <max> 1 </max> </clipto>
            </summer>
            <aerosurface_scale name="fcs/elevator-control">
                <input> fcs/pitch-trim-sum </input>
                <range> <min> -0.35 </min> <max> 0.35 </max> </range>
                <output> fcs/elevator-pos-rad </output>
            </aerosurface_scale>
        </channel>
        <channel name="Roll">
            <aerosurface_scale name="fcs/aileron-control">
                <input> fcs/aileron-cmd-norm </input>
                <range> <min> -0.35 </min> <max> 0.35 </max> </range>
                <output> fcs/left-aileron-pos-rad </output>
            </aerosurface_scale>
        </channel>
        <channel name="Yaw">
            <kinematic name="fcs/rudder-position">
                <input> fcs/rudder-cmd-norm </input>
                <traverse>
                    <setting> <position> -1 </position> <time> 0 </time> </setting>
                    <setting> <position> 1 </position> <time> 2.0 </time> </setting>
                </traverse>
                <output> fcs/rudder-pos-norm </output>
            </kinematic>
            <aerosurface_scale name="fcs/rudder-control">
                <input> fcs/rudder-pos-norm </input>
                <range> <min> -0.4 </min> <max> 0.4 </max> </range>
                <output> fcs/rudder-pos-rad </output>
            </aerosurface_scale>
        </channel>
        <channel name="Throttle">
            <!-- As in the wheel's f16: the command doubled, the upper half of the travel the afterburner. -->
            <pure_gain name="fcs/throttle-control">
                <input> fcs/throttle-cmd-norm[0] </input>
                <gain> 2 </gain>
                <output> fcs/throttle-pos-norm[0] </output>
            </pure_gain>
        </channel>
    </flight_control>
    <aerodynamics>
        <axis name="LIFT">
            <function name="aero/force/CL_alpha">
                <description> Lift: CL = 0.1 + 4.0 alpha </description>
                <product>
                    <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                    <sum> <value> 0.1 </value> <product> <property> aero/alpha-rad </property> <value> 4.0 </value> </product> </sum>
                </product>
            </function>
            <function name="aero/force/CL_de">
                <description> Lift due to elevator </description>
                <product>
                    <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                    <property> fcs/elevator-pos-rad </property> <value> 0.4 </value>
                </product>
            </function>
        </axis>
        <axis name="DRAG">
            <function name="aero/force/CD0">
                <description> Zero-lift drag </description>
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <value> 0.02 </value> </product>
            </function>
            <function name="aero/force/CDi">
                <description> Induced drag </description>
                <product>
                    <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                    <property> aero/cl-squared </property> <value> 0.1 </value>
                </product>
            </function>
        </axis>
        <axis name="SIDE">
            <function name="aero/force/CY_beta">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                          <property> aero/beta-rad </property> <value> -0.9 </value> </product>
            </function>
            <function name="aero/force/CY_dr">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                          <property> fcs/rudder-pos-rad </property> <value> 0.2 </value> </product>
            </function>
        </axis>
        <axis name="ROLL">
            <function name="aero/moment/Cl_beta">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> aero/beta-rad </property> <value> -0.1 </value> </product>
            </function>
            <function name="aero/moment/Cl_p">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> aero/bi2vel </property> <property> velocities/p-aero-rad_sec </property> <value> -0.45 </value> </product>
            </function>
            <function name="aero/moment/Cl_r">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> <value> 0.15 </value> </product>
            </function>
            <function name="aero/moment/Cl_da">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> fcs/left-aileron-pos-rad </property> <value> 0.1 </value> </product>
            </function>
        </axis>
        <axis name="PITCH">
            <function name="aero/moment/Cm0">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
                          <value> 0.02 </value> </product>
            </function>
            <function name="aero/moment/Cm_alpha">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
                          <property> aero/alpha-rad </property> <value> -0.8 </value> </product>
            </function>
            <function name="aero/moment/Cm_de">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
                          <property> fcs/elevator-pos-rad </property> <value> -1.2 </value> </product>
            </function>
            <function name="aero/moment/Cm_q">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
                          <property> aero/ci2vel </property> <property> velocities/q-aero-rad_sec </property> <value> -15 </value> </product>
            </function>
        </axis>
        <axis name="YAW">
            <function name="aero/moment/Cn_beta">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> aero/beta-rad </property> <value> 0.12 </value> </product>
            </function>
            <function name="aero/moment/Cn_r">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> <value> -0.15 </value> </product>
            </function>
            <function name="aero/moment/Cn_dr">
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
                          <property> fcs/rudder-pos-rad </property> <value> -0.1 </value> </product>
            </function>
        </axis>
    </aerodynamics>
</fdm_config>
