"""STUB: being implemented (placeholder so that the package imports)."""

def fit_weibull(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('fit_weibull')


def fit_fractal(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('fit_fractal')


def fragmentation_degree(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('fragmentation_degree')


