"""What the flights say: metrics, matched ramps, comparisons, effects, accelerations, closed loop, replay."""

__all__: list[str] = []
