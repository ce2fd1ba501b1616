<?xml version="1.0"?>
<runscript name="vacuum_failure_in_turn_on_instrument">
  <description>
    A vacuum-pump failure in cloud. The aircraft flies a steady 25 deg right turn on the gyro
    horizon's indicated attitude (ap/on-instrument = 1, as in turn_360_25deg_on_instrument.xml).
    The turn starts at 5 s. The pump fails at 60 s (systems/vacuum/serviceable = 0, the A5M4's
    Systems/vacuum.xml). The suction falls within seconds, the erection stops, and the rotor runs
    down over minutes. The turn goes on to the end (300 s) with no roll-out. Fly it with the
    instrument's rotor option (horizon run --rotor); without it the instrument ignores the suction.
    roll_in_start_s = 5.0 (also the property ap/roll-in-start-s). Trimmed level flight at
    300 km/h, 2,000 m (aircraft/a5m4/init_300kmh_2000m.xml). Events are gated on ap/armed: 1 by
    default (the autopilot declares it), so plain JSBSim flies the script as it is; the plugin holds
    it at 0 while its own trim steps the FDM and arms it once trimmed.
  </description>
  <use aircraft="a5m4" initialize="init_300kmh_2000m"/>
  <run start="-40.0" end="300.0" dt="0.008333333333333333">
    <!-- A timed event's condition sits half a step before the frame it is meant for (ge 4.9958333
         for 5.0 s at dt = 1/120 s): JSBSim adds dt to its clock every frame, and that sum may fall
         just short of the frame's time (from -40 s, 5,400 steps sum to 4.999999999998 s). -->
    <property value="5.0"> ap/roll-in-start-s </property>
    <event name="engage">
      <description>
        Plain JSBSim only: the control trims and setpoints of init_300kmh_2000m (the plugin's trim, written by
        tools/write_trim.py), and the autopilot engaged at the script's start (t = -40 s: the
        time before 0 is the plain run's settle). The plugin trims and engages the
        autopilot itself and sets ap/plugin-trim, so this never fires in its runs.
      </description>
      <condition logic="AND">
        ap/armed eq 1
        ap/plugin-trim eq 0
      </condition>
      <set name="fcs/elevator-cmd-norm" value="-0.0585489"/>
      <set name="fcs/aileron-cmd-norm" value="0.03297"/>
      <set name="fcs/rudder-cmd-norm" value="0.00697425"/>
      <set name="ap/throttle-trim-norm" value="0.818342"/>
      <set name="ap/altitude-setpoint-ft" value="6561.68"/>
      <set name="ap/speed-setpoint-fps" value="273.403"/>
      <set name="ap/engaged" value="1"/>
      <set name="instrumentation/gyro-horizon/cage" value="1"/>
    </event>
    <event name="release the gyro">
      <description>
        Plain JSBSim only: the gyro horizon, caged (held erect) while the engine's manifold
        pressure settles from its initial value (about 3 s), is freed 1 s before the
        roll-in, as the plugin frees it after its own trim.
      </description>
      <condition logic="AND">
        simulation/sim-time-sec ge 3.9958333
        ap/plugin-trim eq 0
      </condition>
      <set name="instrumentation/gyro-horizon/cage" value="0"/>
    </event>
    <event name="modes">
      <condition> ap/armed eq 1 </condition>
      <set name="ap/mode-case-a" value="0"/>
      <set name="ap/bank-hold" value="1"/>
      <set name="ap/coordination" value="1"/>
      <set name="ap/bank-cmd-deg" value="0"/>
      <set name="ap/on-instrument" value="1"/>
      <set name="ap/pitch-cmd-deg">
        <function> <product> <property>attitude/theta-rad</property> <value>57.29577951308232</value> </product> </function>
      </set>
      <set name="ap/pitch-hold" value="1"/>
    </event>
    <event name="roll-in">
      <condition logic="AND">
        simulation/sim-time-sec ge 4.9958333
        ap/armed eq 1
      </condition>
      <set name="ap/bank-cmd-deg" value="25" action="FG_RAMP" tc="0.5"/>
    </event>
    <event name="pump failure">
      <condition logic="AND">
        simulation/sim-time-sec ge 59.9958333
        ap/armed eq 1
      </condition>
      <set name="systems/vacuum/serviceable" value="0"/>
    </event>
  </run>
</runscript>
