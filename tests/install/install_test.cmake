# Script for the install.consumer test (see CMakeLists.txt). Fails with the step that failed.
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer-build)
file(REMOVE_RECURSE ${WORK_DIR})

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${name} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f include/visnav/runtime/scenario.hpp lib/libvisnav_core.a lib/libvisnav_runtime.a bin/visnav
          lib/cmake/visnav/visnavConfig.cmake lib/cmake/visnav/visnavConfigVersion.cmake
          lib/cmake/visnav/visnavTargets.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install test: ${prefix}/${f} was not installed")
  endif()
endforeach()

set(launcher)
if(CXX_LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
step("consumer configure" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${consumer_build}
     -G ${GENERATOR} -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
     ${launcher} -DCMAKE_PREFIX_PATH=${prefix} -DVISNAV_EXPECTED_PREFIX=${prefix})
step("consumer build" ${CMAKE_COMMAND} --build ${consumer_build})
step("consumer run" ${consumer_build}/visnav_consumer ${DATA_DIR}/box.png
     ${DATA_DIR}/box_in_scene.png)
set(consumer_output "${step_output}")
# The Python module, installed beside the library, imports from the prefix's site-packages (no
# ';' in the code: CMake would split the argument there).
if(PYTHON_EXECUTABLE AND PYTHON_INSTALL_DIR)
  step("python module installed" ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_INSTALL_DIR}
       ${PYTHON_EXECUTABLE} -c "import visnav\nprint('python visnav', visnav.__version__, visnav.__file__)")
  if(NOT step_output MATCHES "python visnav [0-9.]+ ${prefix}/")
    message(FATAL_ERROR "install test: visnav imported from elsewhere than ${prefix}:\n${step_output}")
  endif()
  message(STATUS "${step_output}")
  if(NOT EXISTS ${prefix}/${PYTHON_INSTALL_DIR}/visnav.pyi)
    message(FATAL_ERROR "install test: the type stub visnav.pyi is not beside the module")
  endif()
endif()
message(STATUS "consumer output:\n${consumer_output}")
# The box pair: two faces of a box, so F (as `visnav epipolar` finds) with most matches inliers.
foreach(expected "scenario epipolar-homing-points system epipolar-homing\n"
                 "two-view model F inliers [0-9][0-9]+ of [0-9][0-9][0-9]+\n")
  if(NOT consumer_output MATCHES "${expected}")
    message(FATAL_ERROR "install test: consumer output lacks '${expected}':\n${consumer_output}")
  endif()
endforeach()
