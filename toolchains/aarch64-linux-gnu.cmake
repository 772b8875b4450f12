# Cross-build for 64-bit ARM edge boards with Debian's g++-aarch64-linux-gnu; tests run under qemu-user
# (binfmt is not registered on the build machines, so ctest goes through CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr/lib/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# GRCONV_ARM64_SYSROOT (scripts/arm64_sysroot.sh: Debian's arm64 OpenCV, Cyclone DDS, libzip, yaml-cpp)
# builds the whole edge node; without it only the kernels and the int8 executor (GRCONV_KERNELS_ONLY).
if(GRCONV_ARM64_SYSROOT)
  list(APPEND CMAKE_FIND_ROOT_PATH ${GRCONV_ARM64_SYSROOT})
  set(OpenCV_DIR ${CMAKE_CURRENT_LIST_DIR}/arm64-opencv CACHE PATH "OpenCV for the arm64 sysroot")
  # Debian's multiarch headers (dds/features.h, the arm64 OpenCV cvconfig.h, ...); --sysroot would add them,
  # but the cross compiler keeps its own libc and libstdc++ here. (set, not append: CMake reads this file
  # more than once per configure.)
  set(CMAKE_C_FLAGS_INIT "-isystem ${GRCONV_ARM64_SYSROOT}/usr/include/aarch64-linux-gnu")
  set(CMAKE_CXX_FLAGS_INIT "-isystem ${GRCONV_ARM64_SYSROOT}/usr/include/aarch64-linux-gnu")
  # The sysroot's libraries need each other at link time (libopencv_imgcodecs -> libtiff, ...).
  set(rpath_link "")
  foreach(d usr/lib/aarch64-linux-gnu lib/aarch64-linux-gnu usr/lib)
    string(APPEND rpath_link " -Wl,-rpath-link,${GRCONV_ARM64_SYSROOT}/${d}")
  endforeach()
  set(CMAKE_EXE_LINKER_FLAGS_INIT "${rpath_link}")
  set(CMAKE_SHARED_LINKER_FLAGS_INIT "${rpath_link}")
  set(GRCONV_QEMU_ROOT ${GRCONV_ARM64_SYSROOT})
else()
  set(GRCONV_QEMU_ROOT /usr/aarch64-linux-gnu)
endif()
# GRCONV_QEMU_CPU picks the default emulated core: cortex-a76 (dot product, the target floor), max (i8mm),
# cortex-a53 (plain NEON). The environment variable of the same name overrides it per run (qemu-aarch64.sh).
if(NOT DEFINED GRCONV_QEMU_CPU)
  set(GRCONV_QEMU_CPU cortex-a76)
endif()
# The toolchain file runs once per try_compile project too; only the top-level build writes the wrapper.
if(CMAKE_BINARY_DIR AND NOT CMAKE_BINARY_DIR MATCHES "CMakeFiles/CMakeScratch|CMakeFiles/CMakeTmp")
  configure_file(${CMAKE_CURRENT_LIST_DIR}/qemu-aarch64.sh ${CMAKE_BINARY_DIR}/qemu-aarch64.sh @ONLY)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_BINARY_DIR}/qemu-aarch64.sh)
endif()
