"""STUB: being implemented."""

__all__: list[str] = []
