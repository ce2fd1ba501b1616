"""The loop: a producer's blocks of rows to the sinks, the instrument's row steps, a flight's manoeuvres."""

__all__: list[str] = []
