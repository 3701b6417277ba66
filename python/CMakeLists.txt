# The `burrow` Python module (pybind11): the mapping library with numpy in and out. Built into
# build/<preset>/python, so `PYTHONPATH=build/release/python python3 -c "import burrow"` works;
# `make install` puts it into the system python3's site-packages (docs/python.md).
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# A shared object needs position-independent code: the module compiles its own copy of the
# libraries it binds, so the static libraries every other target links keep their code.
# The robot profiles come with the derivation of their mapper configuration (src/robot), which
# validates through the explorer's, terrain's and follower's configurations: their config files
# only, not the processes.
file(GLOB core_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/map/*.cc ${PROJECT_SOURCE_DIR}/src/sensor/*.cc
     ${PROJECT_SOURCE_DIR}/src/mapping/*.cc ${PROJECT_SOURCE_DIR}/src/io/*.cc
     ${PROJECT_SOURCE_DIR}/src/robot/*.cc)
list(APPEND core_sources ${PROJECT_SOURCE_DIR}/src/explore/config.cc
     ${PROJECT_SOURCE_DIR}/src/terrain/config.cc ${PROJECT_SOURCE_DIR}/src/control/path_follower.cc)
add_library(burrow_python_core STATIC ${core_sources})
set_target_properties(burrow_python_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(burrow_python_core PUBLIC ${BURROW_BUILD_INCLUDE_DIR})
target_link_libraries(burrow_python_core PUBLIC Eigen3::Eigen PRIVATE PNG::PNG xxhash burrow_warnings)
target_compile_options(burrow_python_core PRIVATE -fno-semantic-interposition)

pybind11_add_module(burrow_python NO_EXTRAS burrow_module.cc)
set_target_properties(burrow_python PROPERTIES OUTPUT_NAME burrow
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(burrow_python PRIVATE burrow_python_core burrow_warnings)
add_custom_command(TARGET burrow_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different
                           ${CMAKE_CURRENT_SOURCE_DIR}/burrow.pyi ${PROJECT_BINARY_DIR}/python/burrow.pyi)

# Debian's python3 looks for modules of <prefix> in <prefix>/lib/python3.X/dist-packages
# (/usr/local/lib/python3.11/dist-packages for make install's default prefix).
set(burrow_python_site lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
install(TARGETS burrow_python LIBRARY DESTINATION ${burrow_python_site})
install(FILES burrow.pyi DESTINATION ${burrow_python_site})
