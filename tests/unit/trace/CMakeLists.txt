sowsim_add_gtest(NAME trace_image_test
  SOURCES trace_image_test.cpp
  LIBS sowsim::trace
  LABELS unit
  TIMEOUT 60)
if(TARGET sowsim::scene AND TARGET sowsim::analytic AND TARGET sowsim::runner)
  sowsim_add_gtest(NAME trace_job_test
    SOURCES trace_job_test.cpp
    LIBS sowsim::trace sowsim::scene sowsim::analytic sowsim::metrics sowsim::runner
    LABELS unit
    TIMEOUT 60)
  sowsim_add_gtest(NAME trace_dem_test
    SOURCES trace_dem_test.cpp
    LIBS sowsim::trace sowsim::scene sowsim::analytic sowsim::meters sowsim::runner
    LABELS unit
    TIMEOUT 60)
endif()
