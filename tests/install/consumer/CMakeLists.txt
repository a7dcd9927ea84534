# A project using the installed visnav package (tests/install/install_test.cmake builds it).
cmake_minimum_required(VERSION 3.22)
project(visnav_consumer LANGUAGES CXX)
# No C++ standard set here: the installed targets carry cxx_std_20 to their consumers.

find_package(visnav 0.1 CONFIG REQUIRED)
# The package must come from the temporary prefix, not from a build tree or another install.
if(VISNAV_EXPECTED_PREFIX AND NOT visnav_DIR MATCHES "^${VISNAV_EXPECTED_PREFIX}/")
  message(FATAL_ERROR "found visnav in ${visnav_DIR}, expected under ${VISNAV_EXPECTED_PREFIX}")
endif()

add_executable(visnav_consumer main.cpp)
target_link_libraries(visnav_consumer PRIVATE visnav::visnav)
