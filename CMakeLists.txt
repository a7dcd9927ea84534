cmake_minimum_required(VERSION 3.22)
project(visnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VISNAV_WERROR "Treat warnings as errors" OFF)
option(VISNAV_BUILD_TESTS "Build the tests" ON)
option(VISNAV_BUILD_BENCH "Build the benchmarks" ON)
option(VISNAV_BUILD_PYTHON "Build the visnav Python module (pybind11)" ON)

# The Python module links the static libraries, so they must be position independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# visnavConfig.cmake.in finds the same components for consumers of the installed libraries.
# dnn: learning::OnnxGoalRegressor runs networks trained elsewhere (ONNX).
set(VISNAV_OPENCV_COMPONENTS core imgproc imgcodecs videoio calib3d features2d ml video ximgproc
                             dnn)
find_package(OpenCV 4 REQUIRED COMPONENTS ${VISNAV_OPENCV_COMPONENTS})
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

set(VISNAV_WARNINGS -Wall -Wextra -Wpedantic)
if(VISNAV_WERROR)
  list(APPEND VISNAV_WARNINGS -Werror)
endif()

# One static library per module (DESIGN.md layering). Each module links exactly the modules (and
# external libraries) its sources and public headers include, so the CMake graph below is the
# include graph; tests/runtime/module_graph_test.cpp checks that the two agree.
# visnav_<m> is exported as visnav::<m>; the alias lets in-tree code use the installed name.
# EXTRA: further source folders compiled into the module (the runtime's systems/).
set(VISNAV_MODULES)
function(visnav_module name)
  cmake_parse_arguments(M "" "" "DEPS;EXTRA" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  foreach(dir ${M_EXTRA})
    file(GLOB_RECURSE extra CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
    list(FILTER extra EXCLUDE REGEX "_test\\.cpp$")
    list(APPEND srcs ${extra})
  endforeach()
  set(includes $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  add_library(visnav_${name} STATIC ${srcs})
  target_include_directories(visnav_${name} PUBLIC ${includes})
  target_compile_options(visnav_${name} PRIVATE ${VISNAV_WARNINGS})
  # C++20 is part of the interface: a consumer of the installed targets gets it from them.
  target_compile_features(visnav_${name} PUBLIC cxx_std_20)
  target_link_libraries(visnav_${name} PUBLIC ${M_DEPS})
  set_target_properties(visnav_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(visnav::${name} ALIAS visnav_${name})
  set(VISNAV_MODULES ${VISNAV_MODULES} visnav_${name} PARENT_SCOPE)
endfunction()

set(E Eigen3::Eigen)
set(J nlohmann_json::nlohmann_json)
visnav_module(core DEPS fmt::fmt ${J} yaml-cpp)
visnav_module(geometry DEPS ${E})
visnav_module(camera DEPS visnav::core ${E} ${OpenCV_LIBS} ${J} yaml-cpp)
visnav_module(robot DEPS visnav::core visnav::geometry ${E})
visnav_module(vision DEPS visnav::camera visnav::core visnav::geometry ${E} fmt::fmt ${J}
                          ${OpenCV_LIBS})
visnav_module(estimation DEPS visnav::camera visnav::core visnav::geometry visnav::vision ${E} ${J})
visnav_module(mapping DEPS visnav::camera visnav::core visnav::geometry visnav::vision ${E}
                           ${OpenCV_LIBS})
visnav_module(planning DEPS visnav::core visnav::geometry visnav::mapping ${E} ${J} ${OpenCV_LIBS})
visnav_module(control DEPS visnav::camera visnav::core visnav::estimation visnav::geometry
                           visnav::mapping visnav::planning visnav::vision ${E} ${OpenCV_LIBS})
visnav_module(learning DEPS visnav::camera visnav::control visnav::core visnav::geometry
                            visnav::robot visnav::vision ${E} fmt::fmt ${J} ${OpenCV_LIBS})
visnav_module(sim DEPS visnav::camera visnav::core visnav::geometry visnav::mapping visnav::robot
                       visnav::vision ${E} ${OpenCV_LIBS})
visnav_module(io DEPS visnav::camera visnav::core visnav::geometry visnav::robot fmt::fmt ${J}
                      ${OpenCV_LIBS})
# The runtime (scenario, registry, loop, sweep, run outputs, drive, world assembly) and the
# systems it runs (systems/<name>/, one folder each) are one link unit: the registry's one list
# (systems/systems.cpp) names the systems, and the systems are built on the runtime's base
# classes. The systems' headers are internal (found from the source tree, not installed).
visnav_module(runtime EXTRA systems
  DEPS visnav::camera visnav::control visnav::core visnav::estimation visnav::geometry visnav::io
       visnav::learning visnav::mapping visnav::planning visnav::robot visnav::sim visnav::vision
       ${E} fmt::fmt ${J} ${OpenCV_LIBS} yaml-cpp)
target_include_directories(visnav_runtime PRIVATE ${PROJECT_SOURCE_DIR})

# ROS 1 (cmake/ros.cmake): the bag reader and writer and the node's layer, over the runtime. Not
# part of the installed library (its consumers would need ROS); the node is installed.
include(cmake/ros.cmake)
if(VISNAV_HAVE_ROS)
  visnav_module(ros DEPS visnav::camera visnav::core visnav::geometry visnav::io visnav::robot
                         visnav::runtime visnav::vision ${E} fmt::fmt ${OpenCV_LIBS}
                         visnav_ros_deps)
  list(REMOVE_ITEM VISNAV_MODULES visnav_ros)
  # The files that include ROS 1 message headers are C++17: those headers use
  # std::allocator<void>::rebind, removed in C++20 (include/visnav/ros/step_view.hpp).
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/ros/messages.cpp
    ${PROJECT_SOURCE_DIR}/src/ros/bag.cpp ${PROJECT_SOURCE_DIR}/src/ros/ros_io.cpp
    ${PROJECT_SOURCE_DIR}/apps/visnav_ros/main.cpp PROPERTIES COMPILE_OPTIONS -std=c++17)
  add_executable(visnav_ros_node ${PROJECT_SOURCE_DIR}/apps/visnav_ros/main.cpp)
  set_target_properties(visnav_ros_node PROPERTIES OUTPUT_NAME visnav_ros)
  target_compile_options(visnav_ros_node PRIVATE ${VISNAV_WARNINGS})
  target_link_libraries(visnav_ros_node PRIVATE visnav::ros)
  install(TARGETS visnav_ros_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The ROS package roslaunch finds (export ROS_PACKAGE_PATH=<build>/ros): package.xml, the
  # launch files, the rviz configuration (ros/visnav/) and a copy of the node.
  set(VISNAV_ROS_PACKAGE ${PROJECT_BINARY_DIR}/ros/visnav)
  file(GLOB_RECURSE ros_package_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/ros/visnav
       ${PROJECT_SOURCE_DIR}/ros/visnav/*)
  foreach(f ${ros_package_files})
    configure_file(${PROJECT_SOURCE_DIR}/ros/visnav/${f} ${VISNAV_ROS_PACKAGE}/${f} COPYONLY)
  endforeach()
  add_custom_command(TARGET visnav_ros_node POST_BUILD COMMAND ${CMAKE_COMMAND} -E copy
    $<TARGET_FILE:visnav_ros_node> ${VISNAV_ROS_PACKAGE}/visnav_ros)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/ros/visnav
          DESTINATION ${CMAKE_INSTALL_DATADIR}/visnav/ros)
endif()

# visnav::visnav: every module, for consumers that want the whole library.
add_library(visnav_all INTERFACE)
target_link_libraries(visnav_all INTERFACE ${VISNAV_MODULES})
set_target_properties(visnav_all PROPERTIES EXPORT_NAME visnav)
add_library(visnav::visnav ALIAS visnav_all)

# The built-in scenarios are embedded copies of scenarios/*.yaml and scenarios/paper/*/*.yaml.
file(GLOB_RECURSE scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
set(builtin_cpp ${PROJECT_BINARY_DIR}/generated/builtin_scenarios.cpp)
add_custom_command(OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${builtin_cpp} -DDIR=${PROJECT_SOURCE_DIR}/scenarios
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${scenario_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake)
target_sources(visnav_runtime PRIVATE ${builtin_cpp})
# ... and of data/calibration/*.yaml, which built-in scenarios name (perception.calibration).
file(GLOB calibration_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/calibration/*.yaml)
set(builtin_calib_cpp ${PROJECT_BINARY_DIR}/generated/builtin_calibrations.cpp)
add_custom_command(OUTPUT ${builtin_calib_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${builtin_calib_cpp} -DDIR=${PROJECT_SOURCE_DIR}/data/calibration
          -DFUNC=builtin_calibration_texts -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${calibration_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake)
target_sources(visnav_runtime PRIVATE ${builtin_calib_cpp})

file(GLOB cli_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/visnav/*.cpp)
add_executable(visnav ${cli_srcs})
target_compile_options(visnav PRIVATE ${VISNAV_WARNINGS})
target_link_libraries(visnav PRIVATE visnav::runtime CLI11::CLI11)
if(VISNAV_HAVE_ROS)  # `visnav run --bag`, `visnav drive --camera bag:FILE`
  target_link_libraries(visnav PRIVATE visnav::ros)
  target_compile_definitions(visnav PRIVATE VISNAV_HAVE_ROS)
endif()
# The CLI's train and render-chessboards commands use two systems' own functions.
target_include_directories(visnav PRIVATE ${PROJECT_SOURCE_DIR})
# `visnav bench` reads the graf and Middlebury pairs from data/ (VISNAV_DATA_DIR overrides at run
# time).
set_source_files_properties(${PROJECT_SOURCE_DIR}/apps/visnav/bench_two_view_pairs.cpp
  ${PROJECT_SOURCE_DIR}/apps/visnav/bench_middlebury.cpp
  ${PROJECT_SOURCE_DIR}/apps/visnav/bench_model_selection.cpp
  PROPERTIES COMPILE_DEFINITIONS VISNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

include(cmake/install.cmake)

if(VISNAV_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(VISNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VISNAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# libFuzzer harnesses (fuzz/*.cpp, `make fuzz`): clang only. The libraries are built with the
# fuzzer's coverage instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer (any UB
# report aborts, so the fuzzer counts it as a crash); each harness links libFuzzer's main.
option(VISNAV_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang)" OFF)
if(VISNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VISNAV_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  set(fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  foreach(t ${VISNAV_MODULES})
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link ${fuzz_sanitizers})
    endif()
  endforeach()
  # Each harness links only the module it fuzzes, so the first can run before all are built.
  foreach(pair scenario:runtime calibration:camera pfm:vision frames_csv:camera image:vision
               ros_map:mapping visual_map:mapping)
    string(REPLACE ":" ";" pair ${pair})
    list(GET pair 0 name)
    list(GET pair 1 module)
    add_executable(fuzz_${name} ${PROJECT_SOURCE_DIR}/fuzz/harness.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE VISNAV_FUZZ_TARGET=${name})
    target_compile_options(fuzz_${name} PRIVATE ${VISNAV_WARNINGS} -fsanitize=fuzzer
                                                ${fuzz_sanitizers})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${fuzz_sanitizers})
    target_link_libraries(fuzz_${name} PRIVATE visnav::${module})
  endforeach()
  # The CSV and frames.csv readers, compiled into their harness: visnav::io would pull in
  # (and build) every module above it for two files.
  target_sources(fuzz_frames_csv PRIVATE ${PROJECT_SOURCE_DIR}/src/io/csv.cpp
    ${PROJECT_SOURCE_DIR}/src/io/camera_sources.cpp ${PROJECT_SOURCE_DIR}/src/io/json_io.cpp
    ${PROJECT_SOURCE_DIR}/src/io/frame_writer.cpp)
endif()
