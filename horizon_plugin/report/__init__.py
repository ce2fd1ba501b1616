"""The pages: markdown and HTML, the answer's words, a run's summary text."""

__all__: list[str] = []
