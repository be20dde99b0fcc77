<?xml version="1.0"?>
<!--
  jsblin-flightgear: a small test aircraft of the jsblin project (not a real airplane):
  jsblin-kinks (10000 ft, 250 kt CAS; one CFM56 through the c.g.) whose systems read
  properties that only FlightGear provides, as the wheel's models do:

  - its engine takes FlightGear's pilot throttle, /controls/engines/engine/throttle, into
    fcs/throttle-cmd-norm[0] (the fokker50's engine controls);
  - a pushback switch on /sim/model/pushback/position-norm and /gear/gear/wow (the dr1's and
    fokker100's Systems/pushback.xml); nothing else reads it;
  - its lift is there while /controls/flight/wing-fold is not 1 (the Pterosaur's wing fold).

  Standalone JSBSim stops at the first pass (the properties do not exist); at FlightGear's
  starting values (throttle the pilot's, pushback detached, no weight on wheels, wings spread)
  it flies exactly as jsblin-kinks.
-->
<fdm_config name="jsblin-flightgear" version="2.0" release="ALPHA">
    <fileheader>
        <author> jsblin project </author>
        <description> Test aircraft: jsblin-kinks reading properties only FlightGear provides </description>
    </fileheader>
    <metrics>
        <wingarea unit="FT2"> 1000.0 </wingarea>
        <wingspan unit="FT"> 90.0 </wingspan>
        <chord unit="FT"> 11.5 </chord>
        <htailarea unit="FT2"> 300.0 </htailarea>
        <htailarm unit="FT"> 45.0 </htailarm>
        <vtailarea unit="FT2"> 250.0 </vtailarea>
        <vtailarm unit="FT"> 42.0 </vtailarm>
        <location name="AERORP" unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
        <location name="EYEPOINT" unit="IN"> <x> 100 </x> <y> 0 </y> <z> 60 </z> </location>
        <location name="VRP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    </metrics>
    <mass_balance>
        <ixx unit="SLUG*FT2"> 400000 </ixx>
        <iyy unit="SLUG*FT2"> 1100000 </iyy>
        <izz unit="SLUG*FT2"> 1400000 </izz>
        <ixz unit="SLUG*FT2"> 0 </ixz>
        <emptywt unit="LBS"> 54000 </emptywt>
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
        <engine file="CFM56">
            <feed> 0 </feed>
            <thruster file="direct">
                <location unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
                <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
            </thruster>
        </engine>
        <tank type="FUEL">
            <location unit="IN"> <x> 600 </x> <y> 0 </y> <z> 0 </z> </location>
            <type> JET-A </type>
            <capacity unit="LBS"> 8000 </capacity>
            <contents unit="LBS"> 6000 </contents>
        </tank>
    </propulsion>
    <flight_control name="jsblin-flightgear">
        <channel name="Pitch">
            <summer name="fcs/pitch-trim-sum">
                <input> fcs/elevator-cmd-norm </input>
                <input> fcs/pitch-trim-cmd-norm </input>
                <clipto> <min> -1 </min> <max> 1 </max> </clipto>
            </summer>
            <!-- Asymmetric travel: -0.35 rad for command -1, +0.26 rad for +1 (a kink at 0). -->
            <aerosurface_scale name="fcs/elevator-control">
                <input> fcs/pitch-trim-sum </input>
                <range> <min> -0.35 </min> <max> 0.26 </max> </range>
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
            <aerosurface_scale name="fcs/rudder-control">
                <input> fcs/rudder-cmd-norm </input>
                <range> <min> -0.4 </min> <max> 0.4 </max> </range>
                <output> fcs/rudder-pos-rad </output>
            </aerosurface_scale>
        </channel>
        <channel name="Throttle">
            <pure_gain name="fcs/throttle-control">
                <input> fcs/throttle-cmd-norm[0] </input>
                <gain> 1 </gain>
                <output> fcs/throttle-pos-norm[0] </output>
            </pure_gain>
        </channel>
        <channel name="FlightGear">
            <fcs_function name="fcs/jsblin-pilot-throttle">
                <function> <product> <value> 1.0 </value> <property> /controls/engines/engine/throttle </property> </product> </function>
                <output> fcs/throttle-cmd-norm[0] </output>
            </fcs_function>
            <switch name="systems/jsblin/pushback-linked">
                <default value="-1"/>
                <test logic="AND" value="0">
                    /sim/model/pushback/position-norm gt 0.95
                    /gear/gear/wow == 1
                </test>
            </switch>
            <switch name="fcs/jsblin-wing-spread">
                <default value="1"/>
                <test value="0"> /controls/flight/wing-fold eq 1 </test>
            </switch>
        </channel>
    </flight_control>
    <aerodynamics>
        <axis name="LIFT">
            <function name="aero/force/CL_alpha">
                <description> Lift: CL = 0.2 + 4.5 alpha above the breakpoint at alpha 0.0175 rad, slope 3.0/rad below </description>
                <product>
                    <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> fcs/jsblin-wing-spread </property>
                    <table>
                        <independentVar> aero/alpha-rad </independentVar>
                        <tableData>
                            -0.2000  -0.37375
                             0.0175   0.27875
                             0.3000   1.55000
                        </tableData>
                    </table>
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
                    <property> aero/cl-squared </property> <value> 0.04 </value>
                </product>
            </function>
            <function name="aero/force/CD_de">
                <description> Drag due to elevator: abs(elevator), a kink at command 0 </description>
                <product>
                    <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                    <property> fcs/mag-elevator-pos-rad </property> <value> 0.06 </value>
                </product>
            </function>
            <function name="aero/force/CD_beta">
                <description> Drag due to sideslip: abs(beta), a kink at the trim </description>
                <product>
                    <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
                    <abs> <property> aero/beta-rad </property> </abs> <value> 0.2 </value>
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
                <description> Pitching moment at zero alpha: sets the trim elevator near 0 </description>
                <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
                          <value> 0.0190 </value> </product>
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
