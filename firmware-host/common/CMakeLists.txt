# What every program under firmware-host/ shares (a library, not a program): how SIGINT/SIGTERM stop it.
# POSIX and the standard library only, so the edge programs link it too. Headers: "common/<file>.hpp".
add_library(grconv_program_common STATIC stop_signal.cpp)
add_library(grconv::program_common ALIAS grconv_program_common)
target_include_directories(grconv_program_common PUBLIC ${PROJECT_SOURCE_DIR}/firmware-host)
grconv_warnings(grconv_program_common)
