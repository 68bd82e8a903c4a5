# sim_core: the numerical core. Each module under src/<module>/ defines one static library
# sowsim_<module> (alias sowsim::<module>) in its own CMakeLists.txt; sowsim::core bundles them.
# sim_core depends on no other folder of the project.

add_library(sowsim_common INTERFACE)
add_library(sowsim::common ALIAS sowsim_common)
target_include_directories(sowsim_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sowsim_common INTERFACE sowsim::options)

# Order matters: a module may only link modules listed before it.
set(SOWSIM_CORE_MODULES schema metrics analytic geometry dem doe scene meters runner trace)
add_library(sowsim_core INTERFACE)
add_library(sowsim::core ALIAS sowsim_core)
foreach(module IN LISTS SOWSIM_CORE_MODULES)
  add_subdirectory(src/${module})
  target_link_libraries(sowsim_core INTERFACE sowsim::${module})
endforeach()
