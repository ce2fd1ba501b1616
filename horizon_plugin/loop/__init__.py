"""The loop: a producer's samples through the instrument to the sinks, and the manoeuvres found in its columns."""

__all__: list[str] = []
