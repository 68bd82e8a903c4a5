# Tests of sowsim::meters: seed clumps and the DEM meter run.
