add_library(sowsim_metrics STATIC
  spacing.cpp
  fill.cpp
  summary.cpp
  acceptance.cpp
  proportion.cpp)
add_library(sowsim::metrics ALIAS sowsim_metrics)
target_link_libraries(sowsim_metrics PUBLIC sowsim::common)
