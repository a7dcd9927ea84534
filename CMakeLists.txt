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

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d features2d ml video ximgproc)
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
function(visnav_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(srcs)
    add_library(visnav_${name} STATIC ${srcs})
    target_include_directories(visnav_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_compile_options(visnav_${name} PRIVATE ${VISNAV_WARNINGS})
    target_link_libraries(visnav_${name} PUBLIC ${M_DEPS})
  else()  # header-only so far
    add_library(visnav_${name} INTERFACE)
    target_include_directories(visnav_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(visnav_${name} INTERFACE ${M_DEPS})
  endif()
endfunction()

visnav_module(core DEPS Eigen3::Eigen fmt::fmt yaml-cpp nlohmann_json::nlohmann_json)
visnav_module(geometry DEPS visnav_core)
visnav_module(camera DEPS visnav_geometry ${OpenCV_LIBS})
visnav_module(robot DEPS visnav_camera)
visnav_module(vision DEPS visnav_robot)
visnav_module(estimation DEPS visnav_vision)
visnav_module(mapping DEPS visnav_estimation)
visnav_module(planning DEPS visnav_mapping)
visnav_module(control DEPS visnav_planning)
visnav_module(learning DEPS visnav_control)
visnav_module(sim DEPS visnav_learning)
visnav_module(io DEPS visnav_sim)
visnav_module(app DEPS visnav_io)

# The built-in scenarios are embedded copies of scenarios/*.yaml.
file(GLOB scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
set(builtin_cpp ${PROJECT_BINARY_DIR}/generated/builtin_scenarios.cpp)
add_custom_command(OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${builtin_cpp} -DDIR=${PROJECT_SOURCE_DIR}/scenarios
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${scenario_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake)
target_sources(visnav_app PRIVATE ${builtin_cpp})

file(GLOB cli_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/visnav/*.cpp)
add_executable(visnav ${cli_srcs})
target_compile_options(visnav PRIVATE ${VISNAV_WARNINGS})
target_link_libraries(visnav PRIVATE visnav_app CLI11::CLI11)

if(VISNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VISNAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
