# `cmake --install`: headers, the static module libraries, the visnav executable and a CMake
# package (visnavConfig.cmake) with the namespaced targets visnav::<module> and visnav::visnav.
include(CMakePackageConfigHelpers)

set(VISNAV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/visnav)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/visnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${VISNAV_MODULES} visnav_all EXPORT visnavTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})  # include dirs: INSTALL_INTERFACE in visnav_module()
install(TARGETS visnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT visnavTargets NAMESPACE visnav:: DESTINATION ${VISNAV_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/visnavConfig.cmake.in
  ${PROJECT_BINARY_DIR}/visnavConfig.cmake INSTALL_DESTINATION ${VISNAV_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/visnavConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)  # 0.x: minor versions may break the API
install(FILES ${PROJECT_BINARY_DIR}/visnavConfig.cmake ${PROJECT_BINARY_DIR}/visnavConfigVersion.cmake
  DESTINATION ${VISNAV_CMAKE_DIR})
