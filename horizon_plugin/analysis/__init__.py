"""What the flights say: metrics, matched ramps, comparisons, the options' effects, accelerations, the closed loop, replay."""

__all__: list[str] = []
