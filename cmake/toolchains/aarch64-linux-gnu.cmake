# Cross build for arm64 (aarch64) Linux on a Debian x86-64 machine with Debian's cross compiler
# (g++-aarch64-linux-gnu) and the arm64 libraries installed side by side with the native ones
# (Debian multiarch: dpkg --add-architecture arm64; scripts/bootstrap --arm64 does both). The
# arm64 libraries are in /usr/lib/aarch64-linux-gnu, the headers (the same for both
# architectures) in /usr/include, so the root to search is the machine's own /.
# The binaries run here under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR): ctest runs the tests
# and gtest_discover_tests lists them through it. docs/arm64.md has the whole recipe.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Libraries, headers and CMake packages: only the target's (lib/aarch64-linux-gnu, include,
# share). Programs (roscore, rosbag, python3, qemu): the build machine's.
set(CMAKE_FIND_ROOT_PATH /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# qemu-user-static runs arm64 programs without binfmt_misc; the dynamic loader and libraries it
# loads are the multiarch ones (/lib/ld-linux-aarch64.so.1, /usr/lib/aarch64-linux-gnu).
if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
  find_program(BURROW_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
  if(BURROW_QEMU_AARCH64)
    set(CMAKE_CROSSCOMPILING_EMULATOR ${BURROW_QEMU_AARCH64})
  endif()
endif()
