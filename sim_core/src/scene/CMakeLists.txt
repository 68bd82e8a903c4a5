# sowsim_scene: job documents -> typed scenes (schema validation, mapping, semantic checks),
# device / fidelity registries and the material table.
add_library(sowsim_scene STATIC
  registry.cpp
  materials.cpp
  interactions.cpp
  seeds_map.cpp
  checks.cpp
  device_hooks.cpp
  device_cell_wheel.cpp
  device_finger_spoon.cpp
  device_horizontal_disc.cpp
  device_pickup_finger.cpp
  parse.cpp)
add_library(sowsim::scene ALIAS sowsim_scene)
target_link_libraries(sowsim_scene
  PUBLIC sowsim::common sowsim::analytic
  PRIVATE sowsim::schema nlohmann_json::nlohmann_json)
