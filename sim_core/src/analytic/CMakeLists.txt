add_library(sowsim_analytic STATIC
  seeds.cpp
  seed_sampling.cpp
  operating.cpp
  kinematics.cpp
  scene.cpp
  fill_model.cpp
  motor_profile.cpp
  simulate.cpp
  disclosure.cpp
  calibration.cpp
  device_cell_wheel.cpp
  device_finger_spoon.cpp
  device_horizontal_disc.cpp
  device_pickup_finger.cpp)
add_library(sowsim::analytic ALIAS sowsim_analytic)
target_link_libraries(sowsim_analytic PUBLIC sowsim::common sowsim::metrics)
