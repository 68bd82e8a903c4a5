# Browser tests: Debian chromium driven by playwright-core (installed by deploy/install_deps.sh).
find_program(SOWSIM_NODE node)
if(NOT SOWSIM_NODE OR NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/playwright-core)
  message(STATUS "browser tests disabled: node or tests/browser/node_modules/playwright-core missing "
                 "(run deploy/install_deps.sh)")
  return()
endif()

foreach(test_name dashboard sweep_page dem_job_page trade_study_page calibrations_page access openapi_lint)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${test_name}.test.mjs)
    add_test(NAME browser.${test_name}
             COMMAND ${SOWSIM_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${test_name}.test.mjs
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    # A DEM job page waits for bounded DEM jobs (< 60 s each), possibly of several devices.
    if(test_name STREQUAL "dem_job_page")
      set(timeout 400)
    else()
      set(timeout 180)
    endif()
    set_tests_properties(browser.${test_name} PROPERTIES LABELS browser TIMEOUT ${timeout}
      ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR};SOWSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endif()
endforeach()
