<?xml version="1.0"?>
<runscript name="accel_level_200_300kmh">
  <description>
    Level acceleration from 200 to 300 km/h at 2,000 m: the throttle is opened fully at 5 s
    (ap/throttle-manual) and, once at 300 km/h, handed back to the speed loop (set to 300 km/h and
    that speed's trim throttle); the elevator holds altitude, the wings are held level and the ball
    centred throughout. About 19 s at 1.2-1.9 m/s^2, then 16 s at 300 km/h as the horizon recovers.
    scenario kind 1 (ap/scenario-kind: an acceleration, no roll-in), manoeuvre_start_s = 5.0
    (ap/manoeuvre-start-s). Trimmed level flight at 200 km/h, 2,000 m
    (aircraft/a5m4/init_200kmh_2000m.xml). Events are gated on ap/armed: 1 by default (the
    autopilot declares it), so plain JSBSim flies the script as it is; the plugin holds it at 0
    while its own trim steps the FDM and arms it once trimmed.
  </description>
  <use aircraft="a5m4" initialize="init_200kmh_2000m"/>
  <run start="-40.0" end="40.0" dt="0.008333333333333333">
    <!-- A timed event's condition sits half a step before the frame it is meant for (ge 4.9958333
         for 5.0 s at dt = 1/120 s): JSBSim adds dt to its clock every frame, and that sum may fall
         just short of the frame's time (from -40 s, 5,400 steps sum to 4.999999999998 s). -->
    <property value="1"> ap/scenario-kind </property>
    <property value="5.0"> ap/manoeuvre-start-s </property>
    <event name="engage">
      <description>
        Plain JSBSim only: the control trims and setpoints of init_200kmh_2000m (the plugin's trim, written by
        tools/write_trim.py), and the autopilot engaged at the script's start (t = -40 s: the
        time before 0 is the plain run's settle). The plugin trims and engages the
        autopilot itself and sets ap/plugin-trim, so this never fires in its runs.
      </description>
      <condition logic="AND">
        ap/armed eq 1
        ap/plugin-trim eq 0
      </condition>
      <set name="fcs/elevator-cmd-norm" value="-0.159399"/>
      <set name="fcs/aileron-cmd-norm" value="0.0428226"/>
      <set name="fcs/rudder-cmd-norm" value="0.00887325"/>
      <set name="ap/throttle-trim-norm" value="0.655019"/>
      <set name="ap/altitude-setpoint-ft" value="6561.68"/>
      <set name="ap/speed-setpoint-fps" value="182.269"/>
      <set name="ap/engaged" value="1"/>
      <set name="instrumentation/gyro-horizon/cage" value="1"/>
    </event>
    <event name="release the gyro">
      <description>
        Plain JSBSim only: the gyro horizon, caged (held erect) while the engine's manifold
        pressure settles from its initial value (about 3 s), is freed 1 s before the
        manoeuvre, as the plugin frees it after its own trim.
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
      <set name="ap/pitch-hold" value="0"/>
    </event>
    <event name="accelerate">
      <condition logic="AND">
        simulation/sim-time-sec ge 4.9958333
        ap/armed eq 1
      </condition>
      <set name="ap/throttle-manual-norm" value="1"/>
      <set name="ap/throttle-manual" value="1"/>
    </event>
    <event name="at 300 km/h">
      <condition logic="AND">
        velocities/vt-fps ge 273.403
        ap/throttle-manual eq 1
        ap/armed eq 1
      </condition>
      <set name="ap/throttle-trim-norm" value="0.818342"/>
      <set name="ap/speed-setpoint-fps" value="273.403"/>
      <set name="ap/throttle-manual" value="0"/>
    </event>
  </run>
</runscript>
