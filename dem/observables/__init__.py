"""Observables of DEM runs: pure functions of arrays and of a :class:`dem.Result` (SI units).

Nothing here runs the engine, so every measure applies to a live result and to a saved one
(:func:`dem.load_result`) alike.  One module per kind of measure:

* :mod:`~dem.observables.block_frame` — block-frame coordinates ``u`` (along), ``v``
  (across), the mass's thickness normal to the slope;
* :mod:`~dem.observables.damage` — damage ratio, damage per diagonal layer (Zhao 2018);
* :mod:`~dem.observables.fragments` — fragments (components of intact bonds), their size
  distribution and fits;
* :mod:`~dem.observables.runout` — runouts ``L_s``, ``L95``, ``L_c``, the mobility ``H/L``,
  the runout from the momentum series, the cumulative mass along x;
* :mod:`~dem.observables.impact` — impact strain rate and fracture stress (Zhao 2017);
* :mod:`~dem.observables.force_front` — force-front speed, P-wave speed of a packing (Zhao
  2018), the peak stress proxy along x;
* :mod:`~dem.observables.momentum` — momentum gains: of the fragments alone (Zhao 2018), of
  disks burst at a kink (De Blasio & Crosta 2015);
* :mod:`~dem.observables.sub_blocks` — front/rear sub-block velocity and energy changes
  through a curved transition (Lin 2022);
* :mod:`~dem.observables.separation` — sub-block separation at the separation event, as
  Lin 2022 defines it (monitoring particles, bifurcation time);
* :mod:`~dem.observables.force_front_paper` — the force-wave front as Zhao 2018 reads it
  (front curves at fixed times);
* :mod:`~dem.observables.granular` — granular temperature and solid fraction (Tangjia 2020);
* :mod:`~dem.observables.energy` — energy partition at the end of a run;
* :mod:`~dem.observables.fragmentation_sites` — when and where bonds break along a terrain
  profile;
* :mod:`~dem.observables.snapshot` — the per-snapshot set of observables of a bonded run.

The names most users need are re-exported here (the run's :class:`dem.Result` and
:class:`dem.observe.Series` stay in :mod:`dem.observe`, below this package); the fragment finder on plain arrays is
:func:`dem.observables.fragments.fragments` and the break sites
:func:`dem.observables.fragmentation_sites.fragmentation_sites` (the package attributes
``fragments`` and ``fragmentation_sites`` are those modules); the paper-specific measures
of :mod:`~dem.observables.separation` and :mod:`~dem.observables.force_front_paper` are
imported from their modules.

Examples
--------
>>> from dem.observables import damage_ratio, impact_strain_rate
>>> damage_ratio([True, False, False, False]), round(impact_strain_rate(-9.5, 0.095))
(0.25, 100)
"""

from dem.observables.block_frame import BlockFrame, block_frame
from dem.observables.damage import SubdomainDamage, damage_by_subdomain, damage_ratio
from dem.observables.energy import energy_partition
from dem.observables.force_front import (
    ArrivalFit,
    FrontFit,
    arrival_front_speed,
    force_front_speed,
    front_inputs,
    packing_p_wave_speed,
)
from dem.observables.fragments import (
    FragmentTable,
    SizeDistribution,
    SizeFit,
    fit_size_distribution,
    particle_mass,
    size_distribution,
    snapshot_fragments,
)
from dem.observables.granular import (
    GranularTemperature,
    SolidFractionField,
    granular_temperature,
    solid_fraction_field,
)
from dem.observables.impact import fracture_stress, impact_strain_rate
from dem.observables.momentum import fragment_boost
from dem.observables.runout import Runout, runouts
from dem.observables.snapshot import snapshot_observables
from dem.observables.sub_blocks import GroupChange, transition_changes, velocity_change

__all__ = [
    "ArrivalFit",
    "BlockFrame",
    "FragmentTable",
    "FrontFit",
    "GranularTemperature",
    "GroupChange",
    "Runout",
    "SizeDistribution",
    "SizeFit",
    "SolidFractionField",
    "SubdomainDamage",
    "arrival_front_speed",
    "block_frame",
    "damage_by_subdomain",
    "damage_ratio",
    "energy_partition",
    "fit_size_distribution",
    "fragment_boost",
    "force_front_speed",
    "fracture_stress",
    "front_inputs",
    "granular_temperature",
    "impact_strain_rate",
    "packing_p_wave_speed",
    "particle_mass",
    "runouts",
    "size_distribution",
    "snapshot_observables",
    "snapshot_fragments",
    "solid_fraction_field",
    "transition_changes",
    "velocity_change",
]
