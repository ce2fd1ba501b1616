"""horizon_plugin: how wrong an air-driven gyro horizon reads in a turn.

The instrument (:mod:`horizon_plugin.instrument`), the founding paper
(:mod:`horizon_plugin.paper`), the paper's linear-ramp turn entry
(:mod:`horizon_plugin.ramp`), the JSBSim co-simulation
(:mod:`horizon_plugin.cosim`), the MCAP logs (:mod:`horizon_plugin.log`)
and the study that compares them.
"""

__version__ = "0.1.0"
