<?xml version="1.0"?>
<runscript name="turn_360_25deg_on_instrument">
  <description>
    The full 360 deg turn of turn_360_25deg.xml flown as a pilot in cloud flies it: on the gyro
    horizon's indicated attitude (ap/on-instrument = 1). The autopilot's bank hold flies the
    indicated bank (25 deg into the turn, 0 after the roll-out). Its elevator holds the indicated
    pitch at the attitude of the trimmed level flight, captured at t = 0 (ap/pitch-hold). In a
    constant-speed level turn the pitch attitude is very nearly that of level flight. The roll-out
    comes at 357 deg of true heading (the compass). Then 120 s of "straight and level" flight on the
    horizon. Scenario kind 0 (a turn).
    roll_in_start_s = 5.0 (also the property ap/roll-in-start-s). Trimmed level flight at
    300 km/h, 2,000 m (aircraft/a5m4/init_300kmh_2000m.xml). Events are gated on ap/armed: 1 by
    default (the autopilot declares it), so plain JSBSim flies the script as it is; the plugin holds
    it at 0 while its own trim steps the FDM and arms it once trimmed.
  </description>
  <use aircraft="a5m4" initialize="init_300kmh_2000m"/>
  <run start="-40.0" end="245.0" dt="0.008333333333333333">
    <!-- A timed event's condition sits half a step before the frame it is meant for (ge 4.9958333
         for 5.0 s at dt = 1/120 s): JSBSim adds dt to its clock every frame, and that sum may fall
         just short of the frame's time (from -40 s, 5,400 steps sum to 4.999999999998 s). -->
    <property value="5.0"> ap/roll-in-start-s </property>
    <property value="0"> ap/half-turn </property>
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
    <event name="past half turn">
      <condition logic="AND">
        attitude/psi-deg ge 170
        attitude/psi-deg le 190
        ap/armed eq 1
      </condition>
      <set name="ap/half-turn" value="1"/>
    </event>
    <event name="roll-out">
      <condition logic="AND">
        attitude/psi-deg ge 357
        ap/half-turn eq 1
        ap/armed eq 1
      </condition>
      <set name="ap/bank-cmd-deg" value="0" action="FG_RAMP" tc="0.5"/>
    </event>
  </run>
</runscript>
