"""The founding paper: its kinematics and regimes, its tables and their reproduction, its linear ramp."""

__all__: list[str] = []
