# Tests of the per-device DEM geometry builders (sim_core/src/meters/<device>_geometry.cpp), one
# target per device.
