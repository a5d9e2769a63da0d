"""Writers of the run outputs that other tools read, one module per format.

* :mod:`dem.formats.fields` — units and descriptions of the series and snapshot fields
  (from the declarations), group names of a result;
* :mod:`dem.formats.netcdf` — the series as an :class:`xarray.Dataset` and ``series.nc``;
* :mod:`dem.formats.h5md` — ``trajectory.h5`` in the H5MD layout, and its reader;
* :mod:`dem.formats.vtk` — ParaView multiblock files (disks, terrain, bonds, contacts);
* :mod:`dem.formats.provenance` — the git commit of the code that ran;
* :mod:`dem.formats.runlog` — the ``run.log`` of a run folder.

:mod:`dem.io` dispatches to these; each imports its optional library (xarray, h5py,
meshio) only when called.
"""

#: how to install the optional output libraries in a source checkout
INSTALL_IO = 'python -m pip install -e ".[io]"'
