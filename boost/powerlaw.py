"""STUB: being implemented (placeholder so that the package imports)."""

def powerlaw_moment(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('powerlaw_moment')


def sample_fragment_masses(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('sample_fragment_masses')


def population_boost_ratio(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('population_boost_ratio')


def fragment_count(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('fragment_count')


