# The `burrow` Python module (pybind11): the library with numpy in and out. Built into
# build/<preset>/python, so `PYTHONPATH=build/release/python python3 -c "import burrow"` works;
# `make install` puts it into the system python3's site-packages (docs/python.md).
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# The module links the libraries the CLI links (built position-independent for it, see
# cmake/BurrowModule.cmake): mapping, terrain, recording, missions. Their symbols stay inside the
# shared object (--exclude-libs): the module exports its init function alone.
pybind11_add_module(burrow_python NO_EXTRAS burrow_module.cc terrain.cc recording.cc mission.cc
                    map3d.cc)
set_target_properties(burrow_python PROPERTIES OUTPUT_NAME burrow
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(burrow_python PRIVATE burrow::mapping burrow::io burrow::robot
                      burrow::terrain burrow::recording burrow::mission burrow::map3d
                      nlohmann_json::nlohmann_json burrow_warnings)
target_link_options(burrow_python PRIVATE -Wl,--exclude-libs,ALL)
# The stub beside the module, copied again whenever it changes (not only when the module links).
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/burrow.pyi
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/python
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different
                           ${CMAKE_CURRENT_SOURCE_DIR}/burrow.pyi ${PROJECT_BINARY_DIR}/python/burrow.pyi
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/burrow.pyi)
add_custom_target(burrow_python_stub ALL DEPENDS ${PROJECT_BINARY_DIR}/python/burrow.pyi)
add_dependencies(burrow_python burrow_python_stub)

# Debian's python3 looks for modules of <prefix> in <prefix>/lib/python3.X/dist-packages
# (/usr/local/lib/python3.11/dist-packages for make install's default prefix).
set(burrow_python_site lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
install(TARGETS burrow_python LIBRARY DESTINATION ${burrow_python_site})
install(FILES burrow.pyi DESTINATION ${burrow_python_site})
