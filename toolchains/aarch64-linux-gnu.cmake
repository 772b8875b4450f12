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
# GRCONV_QEMU_CPU picks the emulated core: cortex-a76 (dot product, the target floor), max (i8mm), cortex-a53.
if(NOT DEFINED GRCONV_QEMU_CPU)
  set(GRCONV_QEMU_CPU cortex-a76)
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static;-cpu;${GRCONV_QEMU_CPU};-L;/usr/aarch64-linux-gnu)
