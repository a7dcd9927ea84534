find_package(GTest REQUIRED)
include(GoogleTest)

# Per-test timeout (s). Sanitizer builds run 5-15x slower, so `make test SANITIZE=...` raises it.
set(VISNAV_TEST_TIMEOUT 600 CACHE STRING "ctest timeout of each test, in seconds")

# One test executable per folder of tests/ (core, geometry, ..., scenario, cli).
function(visnav_tests dir lib)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${dir}_tests ${srcs})
  target_compile_options(${dir}_tests PRIVATE ${VISNAV_WARNINGS})
  target_link_libraries(${dir}_tests PRIVATE ${lib} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${dir}_tests PRIVATE
    VISNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VISNAV_CLI="$<TARGET_FILE:visnav>")
  if(dir STREQUAL "cli" OR dir STREQUAL "scenario")
    add_dependencies(${dir}_tests visnav)  # these run the CLI
  endif()
  gtest_discover_tests(${dir}_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES TIMEOUT ${VISNAV_TEST_TIMEOUT}
    # Trained models (learned-servo) go to the build tree, not the user's ~/.cache.
    ENVIRONMENT "VISNAV_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
endfunction()

foreach(m core geometry camera robot vision estimation mapping planning control learning sim io app)
  visnav_tests(${m} visnav_${m})
endforeach()
visnav_tests(scenario visnav_app)
visnav_tests(cli visnav_app)
visnav_tests(data visnav_app)

# Installs the build into a temporary prefix and builds a consumer with find_package(visnav).
add_subdirectory(install)

# The Python module's unittest suite, one ctest test per TestCase (they run in parallel).
if(TARGET visnav_python)
  foreach(case RunTest TwoViewTest CalibrateTest DisparityTest ErrorTest)
    add_test(NAME python.${case}
      COMMAND ${VISNAV_PYTHON} -m unittest -v test_visnav.${case}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/python/tests)
    set_tests_properties(python.${case} PROPERTIES LABELS python TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${VISNAV_PYTHON_DIR};VISNAV_CLI=$<TARGET_FILE:visnav>;VISNAV_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
