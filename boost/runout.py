"""STUB: being implemented (placeholder so that the package imports)."""

def sliding_runout(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('sliding_runout')


def runout_increase(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('runout_increase')


def mobility_ratio(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('mobility_ratio')


def fahrboschung_deg(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('fahrboschung_deg')


