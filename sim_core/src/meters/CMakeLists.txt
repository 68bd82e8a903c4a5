# sowsim_meters: the four seed meters in DEM — parametric geometry per device (one builder file
# each), seeds as fitted multi-sphere clumps, and one DEM replicate of a meter (walls, insertion to
# the declared layer, pocket read-out, release events).
add_library(sowsim_meters STATIC
  meter_geometry.cpp
  cell_wheel_geometry.cpp
  cell_wheel_layout.cpp
  cell_wheel_rim.cpp
  cell_wheel_every_part.cpp
  mesh_building.cpp
  finger_spoon_geometry.cpp
  finger_spoon_cam.cpp
  finger_spoon_mesh.cpp
  finger_spoon_every_part.cpp
  finger_spoon_layout.cpp
  finger_spoon_report.cpp
  horizontal_disc_geometry.cpp
  pickup_finger_geometry.cpp
  pickup_finger_splint.cpp
  pickup_finger_clearing.cpp
  pickup_finger_rocking.cpp
  pickup_finger_every_part.cpp
  every_part_shapes.cpp
  seed_shapes.cpp
  kidney_clump.cpp
  meter_run.cpp
  meter_run_setup.cpp
  meter_run_feed.cpp
  meter_run_events.cpp
  meter_run_pockets.cpp
  meter_run_observe.cpp
  meter_run_checkpoint.cpp
  meter_run_summary.cpp
  dem_fall.cpp
  meter_checkpoint.cpp
  run_build.cpp
  rocking_contact.cpp
  run_seeds.cpp
  angle_of_repose.cpp
  repose_fit.cpp)
add_library(sowsim::meters ALIAS sowsim_meters)
target_include_directories(sowsim_meters PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sowsim_meters
  PUBLIC sowsim::common sowsim::geometry sowsim::dem sowsim::scene sowsim::analytic
         sowsim::metrics
  PRIVATE OpenMP::OpenMP_CXX)
