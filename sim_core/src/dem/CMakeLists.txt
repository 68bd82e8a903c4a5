add_library(sowsim_dem STATIC
  clump_template.cpp
  material.cpp
  population.cpp
  simulation.cpp
  checkpoint.cpp
  neighbour.cpp
  walls.cpp
  wall_rocking.cpp
  step.cpp
  run.cpp
  observe.cpp
  insertion.cpp
  time_step.cpp
  clump_contact.cpp
  clump_step_limit.cpp)
add_library(sowsim::dem ALIAS sowsim_dem)
target_include_directories(sowsim_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sowsim_dem
  PUBLIC sowsim::common sowsim::geometry Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX)
# sqrt without errno and no FP-trap assumptions let the contact loop vectorise (one SIMD lane per
# contact). Neither changes any computed value: no reassociation, IEEE rounding kept.
# No FMA contraction: GCC contracts a*b+c differently in the vectorised and the scalar form of the
# contact loop, so a contact's force depended on whether it fell in the SIMD body or the remainder
# (and on whether the loop vectorised at all). Without contraction both give bit-identical results
# (settle scene, 17113 steps: same rebuilds, contacts and energies for the scalar and SIMD kernels).
target_compile_options(sowsim_dem PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
