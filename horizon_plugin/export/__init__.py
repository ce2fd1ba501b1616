"""The instrument for other hosts: a JSBSim ``<system>`` (FlightGear's names too) and an FMI 2.0 FMU."""

__all__: list[str] = []
