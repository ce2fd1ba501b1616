"""The instrument for other hosts: a JSBSim ``<system>`` (under FlightGear's names too) and an FMI co-simulation FMU."""

__all__: list[str] = []
