"""Many flights: the study, sweeps on a local pool or Dask, the bench."""

__all__: list[str] = []
