"""STUB: being implemented (placeholder so that the package imports)."""

def two_clast(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('two_clast')


def TwoClastResult(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('TwoClastResult')


def critical_slope_deg(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('critical_slope_deg')


