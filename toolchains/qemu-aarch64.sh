#!/usr/bin/env bash
# CMAKE_CROSSCOMPILING_EMULATOR for the aarch64 build: runs a target program under qemu-user with the core
# named by $GRCONV_QEMU_CPU at run time (cortex-a76: dot product, the target floor; max: i8mm; cortex-a53:
# plain NEON), so one build is tested on every core: `GRCONV_QEMU_CPU=max ctest`. The default is the one
# chosen at configure time.
exec qemu-aarch64-static -cpu "${GRCONV_QEMU_CPU:-@GRCONV_QEMU_CPU@}" -L /usr/aarch64-linux-gnu "$@"
