find_package(GTest REQUIRED)
include(GoogleTest)

# Per-test timeout (s). Sanitizer builds run 5-15x slower, so `make test SANITIZE=...` raises it.
set(VISNAV_TEST_TIMEOUT 600 CACHE STRING "ctest timeout of each test, in seconds")

# One test executable per folder: tests/<module>/ (unit tests of a module), systems/<name>/ (a
# system's own tests: `*_scenario_test.cpp` are its closed-loop runs, the rest unit tests of its
# glue), tests/scenario/ (closed loops across systems), tests/cli/ (the command line).
# Labels: `unit` (make unit: the edit-compile-test loop), `scenario` (closed-loop runs on rendered
# images), `integration` (the CLI, the install, Python); `make test` runs all three.
function(visnav_tests name label)
  cmake_parse_arguments(T "" "" "SOURCES;LINK" ${ARGN})
  if(NOT T_SOURCES)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_compile_options(${name} PRIVATE ${VISNAV_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # systems/, tests/support
  target_link_libraries(${name} PRIVATE ${T_LINK} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VISNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VISNAV_CLI="$<TARGET_FILE:visnav>")
  if(NOT label STREQUAL "unit")
    add_dependencies(${name} visnav)  # these run the CLI
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES TIMEOUT ${VISNAV_TEST_TIMEOUT} LABELS ${label}
    # Trained models (learned-servo) go to the build tree, not the user's ~/.cache.
    ENVIRONMENT "VISNAV_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
endfunction()

# A module's tests link the module, plus what the tests themselves use beyond it: the renderer for
# the vision tests' rendered pairs, the camera mount for the estimation and control tests.
set(test_links_camera visnav::geometry)
set(test_links_vision visnav::sim)
set(test_links_estimation visnav::robot)
set(test_links_control visnav::robot)
foreach(m core geometry camera robot vision estimation mapping planning control learning sim io
          runtime)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/*_test.cpp)
  visnav_tests(${m}_tests unit SOURCES ${srcs} LINK visnav::${m} ${test_links_${m}})
endforeach()
file(GLOB system_dirs LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/systems/*)
foreach(dir ${system_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(system ${dir} NAME)
  file(GLOB tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  file(GLOB scenario_tests CONFIGURE_DEPENDS ${dir}/*_scenario_test.cpp)
  if(scenario_tests)
    list(REMOVE_ITEM tests ${scenario_tests})
  endif()
  visnav_tests(system_${system}_tests unit SOURCES ${tests} LINK visnav::runtime)
  visnav_tests(system_${system}_scenario_tests scenario SOURCES ${scenario_tests} LINK visnav::runtime)
endforeach()
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*_test.cpp)
visnav_tests(scenario_tests scenario SOURCES ${srcs} LINK visnav::runtime)
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
visnav_tests(cli_tests integration SOURCES ${srcs} LINK visnav::runtime)

# ROS 1 (cmake/ros.cmake): the message and bag layer (C++17, like the sources that include ROS
# message headers), and the node against a roscore of its own (tests/ros/test_ros_node.py).
if(VISNAV_HAVE_ROS)
  visnav_tests(ros_tests unit SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ros/ros_test.cpp LINK visnav::ros)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/ros/ros_test.cpp
    PROPERTIES COMPILE_OPTIONS -std=c++17)
  foreach(case test_ros_node.NodeReplayTest test_ros_node.BadCameraInfoTest
               test_ros_node.EpipolarBagReplayTest)
    add_test(NAME ros.${case} COMMAND /usr/bin/python3 -m unittest -v ${case}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ros)
    set_tests_properties(ros.${case} PROPERTIES LABELS integration TIMEOUT 600
      ENVIRONMENT "VISNAV_CLI=$<TARGET_FILE:visnav>;VISNAV_ROS_NODE=$<TARGET_FILE:visnav_ros_node>;VISNAV_ROS_PACKAGE_PATH=${PROJECT_BINARY_DIR}/ros;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# Installs the build into a temporary prefix and builds a consumer with find_package(visnav).
add_subdirectory(install)

# The Python module's unittest suite, one ctest test per TestCase (they run in parallel).
if(TARGET visnav_python)
  foreach(case test_visnav.RunTest test_visnav.TwoViewTest test_visnav.CalibrateTest
          test_visnav.DisparityTest test_visnav.ListsTest test_visnav.FovPathTest
          test_visnav.PlanTest test_visnav.ErrorTest test_simulation.SteppedRunTest
          test_simulation.PythonControllerTest test_simulation.DatasetTest
          test_simulation.OnnxLoopTest test_docs.DocsTest test_stub.StubTest)
    add_test(NAME python.${case}
      COMMAND ${VISNAV_PYTHON} -m unittest -v ${case}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/python/tests)
    set_tests_properties(python.${case} PROPERTIES LABELS integration TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${VISNAV_PYTHON_DIR};VISNAV_CLI=$<TARGET_FILE:visnav>;VISNAV_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# `visnav schema` validates every built-in scenario and rejects mutated ones, checked by a real
# JSON Schema validator (python3-jsonschema), as an editor would use it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME schema.validates_builtin_scenarios
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate_scenarios.py
          $<TARGET_FILE:visnav> ${PROJECT_SOURCE_DIR}/scenarios)
set_tests_properties(schema.validates_builtin_scenarios PROPERTIES LABELS integration TIMEOUT 600
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
