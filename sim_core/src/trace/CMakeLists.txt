# sowsim_trace: HDF5 trace images (image_*.cpp: a generic writer/reader on in-memory files) and
# the layout of schemas/trace.md for a job (job_trace.cpp, dem_trace.cpp, job_output_trace.cpp) and
# the XDMF sidecar of its particle frames (xdmf.cpp).
add_library(sowsim_trace STATIC
  image_writer.cpp
  image_direct.cpp
  image_reader.cpp
  image_json.cpp
  xdmf.cpp)
add_library(sowsim::trace ALIAS sowsim_trace)
target_link_libraries(sowsim_trace
  PUBLIC sowsim::common
  PRIVATE hdf5::hdf5 nlohmann_json::nlohmann_json)

if(TARGET sowsim::scene AND TARGET sowsim::analytic AND TARGET sowsim::meters)
  target_sources(sowsim_trace PRIVATE job_trace.cpp dem_trace.cpp)
  target_link_libraries(sowsim_trace PUBLIC sowsim::scene sowsim::analytic sowsim::metrics
                                            sowsim::meters)
  target_compile_definitions(sowsim_trace PRIVATE SOWSIM_VERSION="${PROJECT_VERSION}")
endif()
if(TARGET sowsim::runner)
  target_sources(sowsim_trace PRIVATE job_output_trace.cpp)
  target_link_libraries(sowsim_trace PUBLIC sowsim::runner)
endif()
