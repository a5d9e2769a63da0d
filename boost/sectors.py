"""STUB: being implemented (placeholder so that the package imports)."""

def boost_ratio(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('boost_ratio')


def momentum_gain(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('momentum_gain')


def lab_frame_boost_ratio(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('lab_frame_boost_ratio')


