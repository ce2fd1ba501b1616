"""The bottom layer: errors, owned outputs, bounds, signals, shipped data, JSBSim's property names."""

__all__: list[str] = []
