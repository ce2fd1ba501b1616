"""The figures, with matplotlib imported lazily: the study's plots, a flight's plots, the horizon's faces."""

__all__: list[str] = []
