#!/usr/bin/env bash
# CMAKE_CROSSCOMPILING_EMULATOR for the aarch64 build: runs a target program under qemu-user with the core
# named by $GRCONV_QEMU_CPU at run time (cortex-a76: dot product, the target floor; max: i8mm; cortex-a53:
# plain NEON), so one build is tested on every core: `GRCONV_QEMU_CPU=max ctest`. The default is the one
# chosen at configure time. The loader and libraries come from the cross toolchain's root, or from the arm64
# sysroot (GRCONV_ARM64_SYSROOT) when the build has one.
exec qemu-aarch64-static -cpu "${GRCONV_QEMU_CPU:-@GRCONV_QEMU_CPU@}" -L "@GRCONV_QEMU_ROOT@" "$@"
