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
set(VISNAV_OPENCV_COMPONENTS core imgproc imgcodecs videoio calib3d features2d ml video ximgproc)
find_package(OpenCV 4 REQUIRED COMPONENTS ${VISNAV_OPENCV_COMPONENTS})
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

set(VISNAV_WARNINGS -Wall -Wextra -Wpedantic)
if(VISNAV_WERROR)
  list(APPEND VISNAV_WARNINGS -Werror)
endif()

# One static library per module (DESIGN.md layering): a module links only the modules above it,
# so the layering is enforced by the linker and a broken module does not block the others.
# visnav_<m> is exported as visnav::<m>; the alias lets in-tree code use the installed name.
set(VISNAV_MODULES)
function(visnav_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  set(includes $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(srcs)
    add_library(visnav_${name} STATIC ${srcs})
    target_include_directories(visnav_${name} PUBLIC ${includes})
    target_compile_options(visnav_${name} PRIVATE ${VISNAV_WARNINGS})
    target_link_libraries(visnav_${name} PUBLIC ${M_DEPS})
  else()  # header-only so far
    add_library(visnav_${name} INTERFACE)
    target_include_directories(visnav_${name} INTERFACE ${includes})
    target_link_libraries(visnav_${name} INTERFACE ${M_DEPS})
  endif()
  set_target_properties(visnav_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(visnav::${name} ALIAS visnav_${name})
  set(VISNAV_MODULES ${VISNAV_MODULES} visnav_${name} PARENT_SCOPE)
endfunction()

visnav_module(core DEPS Eigen3::Eigen fmt::fmt yaml-cpp nlohmann_json::nlohmann_json)
visnav_module(geometry DEPS visnav::core)
visnav_module(camera DEPS visnav::geometry ${OpenCV_LIBS})
visnav_module(robot DEPS visnav::camera)
visnav_module(vision DEPS visnav::robot)
visnav_module(estimation DEPS visnav::vision)
visnav_module(mapping DEPS visnav::estimation)
visnav_module(planning DEPS visnav::mapping)
visnav_module(control DEPS visnav::planning)
visnav_module(learning DEPS visnav::control)
visnav_module(sim DEPS visnav::learning)
visnav_module(io DEPS visnav::sim)
visnav_module(app DEPS visnav::io)

# visnav::visnav: everything (the modules form a chain, but consumers should not need to know).
add_library(visnav_all INTERFACE)
target_link_libraries(visnav_all INTERFACE ${VISNAV_MODULES})
set_target_properties(visnav_all PROPERTIES EXPORT_NAME visnav)
add_library(visnav::visnav ALIAS visnav_all)

# The built-in scenarios are embedded copies of scenarios/*.yaml.
file(GLOB scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
set(builtin_cpp ${PROJECT_BINARY_DIR}/generated/builtin_scenarios.cpp)
add_custom_command(OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${builtin_cpp} -DDIR=${PROJECT_SOURCE_DIR}/scenarios
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${scenario_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake)
target_sources(visnav_app PRIVATE ${builtin_cpp})
# ... and of data/calibration/*.yaml, which built-in scenarios name (perception.calibration).
file(GLOB calibration_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/calibration/*.yaml)
set(builtin_calib_cpp ${PROJECT_BINARY_DIR}/generated/builtin_calibrations.cpp)
add_custom_command(OUTPUT ${builtin_calib_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${builtin_calib_cpp} -DDIR=${PROJECT_SOURCE_DIR}/data/calibration
          -DFUNC=builtin_calibration_texts -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${calibration_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake)
target_sources(visnav_app PRIVATE ${builtin_calib_cpp})

file(GLOB cli_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/visnav/*.cpp)
add_executable(visnav ${cli_srcs})
target_compile_options(visnav PRIVATE ${VISNAV_WARNINGS})
target_link_libraries(visnav PRIVATE visnav::app CLI11::CLI11)
# `visnav bench` reads the graf pair from data/ (VISNAV_DATA_DIR overrides at run time).
set_source_files_properties(${PROJECT_SOURCE_DIR}/apps/visnav/bench_two_view_pairs.cpp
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
  foreach(pair scenario:app calibration:camera pfm:vision frames_csv:camera image:vision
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
