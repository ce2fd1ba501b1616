"""The instrument: parameters, mounting, the step's equations (compiled or not), its record, the batch."""

__all__: list[str] = []
