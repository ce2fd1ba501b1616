"""The instrument: its parameters, its mounting, the step's equations (compiled or plain Python), its record and the batch."""

__all__: list[str] = []
