"""The founding paper: its kinematics and 2-D regimes, its published tables and their reproduction, its linear ramp."""

__all__: list[str] = []
