# `cmake --install` into a temporary prefix, then configure, build and run tests/install/consumer
# against it. It consumes the static libraries already built, so it compiles one small file.
add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DDATA_DIR=${PROJECT_SOURCE_DIR}/data
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DPYTHON_EXECUTABLE=${VISNAV_PYTHON}
    -DPYTHON_INSTALL_DIR=${VISNAV_PYTHON_INSTALL_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS "integration;install" TIMEOUT 300
  RESOURCE_LOCK install_prefix)
