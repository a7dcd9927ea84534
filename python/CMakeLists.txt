# The `visnav` Python module (pybind11), built into <build>/python/ (PYTHONPATH=<build>/python).
# Debian's interpreter by default: it has numpy, a pyenv/virtualenv python on PATH may not.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the visnav module")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG REQUIRED)  # after Python3: uses the FindPython3 result

# NO_EXTRAS: no LTO and no stripping, which would only slow the link of the big static libraries.
pybind11_add_module(visnav_python MODULE NO_EXTRAS
  visnav_module.cpp convert.cpp simulation.cpp)
set_target_properties(visnav_python PROPERTIES OUTPUT_NAME visnav
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_compile_options(visnav_python PRIVATE ${VISNAV_WARNINGS})
target_compile_definitions(visnav_python PRIVATE VISNAV_VERSION="${PROJECT_VERSION}")
target_link_libraries(visnav_python PRIVATE visnav::visnav)

# For tests/CMakeLists.txt.
set(VISNAV_PYTHON ${Python3_EXECUTABLE} PARENT_SCOPE)
set(VISNAV_PYTHON_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)

# `cmake --install` puts the module beside the library, in the prefix's site-packages
# (lib/python3.X/dist-packages: on Debian's sys.path for the /usr/local prefix; elsewhere
# PYTHONPATH=<prefix>/lib/python3.X/dist-packages).
set(VISNAV_PYTHON_INSTALL_DIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where cmake --install puts the visnav Python module (relative to the prefix)")
install(TARGETS visnav_python LIBRARY DESTINATION ${VISNAV_PYTHON_INSTALL_DIR})
# The type stub beside the module (an IDE reads it from PYTHONPATH like the module).
configure_file(visnav.pyi ${PROJECT_BINARY_DIR}/python/visnav.pyi COPYONLY)
install(FILES visnav.pyi DESTINATION ${VISNAV_PYTHON_INSTALL_DIR})
set(VISNAV_PYTHON_INSTALL_DIR ${VISNAV_PYTHON_INSTALL_DIR} PARENT_SCOPE)
