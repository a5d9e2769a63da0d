"""STUB: being implemented (placeholder so that the package imports)."""

def p_wave_speed(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('p_wave_speed')


def rock_mass_ucs(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('rock_mass_ucs')


def contact_time(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('contact_time')


def damping_ratio_from_restitution(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('damping_ratio_from_restitution')


def restitution_from_damping_ratio(*args, **kwargs):  # pragma: no cover - stub
    raise NotImplementedError('restitution_from_damping_ratio')


