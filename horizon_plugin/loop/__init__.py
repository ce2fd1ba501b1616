"""The loop: a producer's rows through the instrument to the sinks; the manoeuvres found in its columns."""

__all__: list[str] = []
