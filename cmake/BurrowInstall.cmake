# `cmake --install` (and `make install`): the libraries, their headers and the CLI, plus a CMake
# package so that another project can find_package(burrow) and link burrow::map etc.
# Headers go to <prefix>/include/burrow/<module>/*.h and <prefix>/include is the include
# directory: they are included as "burrow/map/cell.h", as in the source tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BURROW_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/burrow)
set(burrow_installed_modules map map3d terrain sensor mapping control explore io recording report robot offline sim
                             mission)
set(burrow_installed_targets burrow_warnings)  # linked privately: named in the static link lines
foreach(module IN LISTS burrow_installed_modules)
  list(APPEND burrow_installed_targets burrow_${module})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/${module}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/burrow FILES_MATCHING PATTERN "*.h")
endforeach()
set_target_properties(burrow_warnings PROPERTIES EXPORT_NAME warnings)

install(TARGETS ${burrow_installed_targets} EXPORT burrowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS burrow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT burrowTargets NAMESPACE burrow:: DESTINATION ${BURROW_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/burrowConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/burrowConfig.cmake
                              INSTALL_DESTINATION ${BURROW_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/burrowConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/burrowConfig.cmake ${PROJECT_BINARY_DIR}/burrowConfigVersion.cmake
        DESTINATION ${BURROW_INSTALL_CMAKEDIR})
