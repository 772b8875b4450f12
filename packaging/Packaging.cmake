# Install layout and the Debian packages (`cmake --build <dir> --target package` after configuring with
# -DCMAKE_INSTALL_PREFIX=/usr; packaging/build_deb.sh does both and smoke-tests the result). Two packages:
#   grconv-edge   what runs on the board: grconv-edge, grconv-bench, grconv-echo (runtime only, no offline
#                 tools), the model, the sample scenes, the unit and the configuration; built for amd64 and arm64
#   grconv-tools  the grconv CLI (import, quantize, eval, synth, train, ...), the controller and the simulators;
#                 amd64 builds only (a cross build packages the edge)
#   <prefix>/bin/<program>                (firmware-host/CMakeLists.txt: GRCONV_EDGE_PROGRAMS)
#   <prefix>/share/grconv/models/        the bundled default model(s) from models/, when the tree has them
#   <prefix>/share/grconv/scenes/         the four synthetic sample frames (try: --source cornell:<that folder>)
#   <prefix>/share/grconv/dds/loopback.xml  the loopback-only Cyclone DDS configuration (paths.cpp finds it)
#   <prefix>/lib/systemd/system/grconv-edge.service  (ExecStart points at <prefix>/bin)
#   <sysconfdir>/grconv/edge.toml, cyclonedds.xml    the service's configuration (dpkg conffiles)
include(GNUInstallDirs)

set(GRCONV_PACKAGING_DIR ${CMAKE_CURRENT_LIST_DIR})
set(GRCONV_SYSCONF_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/grconv)  # /etc/grconv for the /usr prefix

install(FILES ${PROJECT_SOURCE_DIR}/drivers/dds/loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/grconv/dds COMPONENT edge)
# The folder must exist for data_dir() to pick the installed share/grconv; it holds the model files of models/.
install(FILES ${GRCONV_PACKAGING_DIR}/models-README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/grconv/models
        RENAME README.md COMPONENT edge)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/grconv/scenes COMPONENT edge
        FILES_MATCHING PATTERN "pcd*" PATTERN "camera.json")
if(EXISTS ${PROJECT_SOURCE_DIR}/models)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/grconv/models
          COMPONENT edge
          FILES_MATCHING PATTERN "*.grcv")
endif()

# The unit and the service's configuration, with this install's paths.
configure_file(${GRCONV_PACKAGING_DIR}/systemd/grconv-edge.service.in
               ${CMAKE_CURRENT_BINARY_DIR}/packaging/grconv-edge.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/packaging/grconv-edge.service DESTINATION lib/systemd/system COMPONENT edge)
install(FILES ${PROJECT_SOURCE_DIR}/firmware-host/grconv-edge/grconv-edge.example.toml DESTINATION ${GRCONV_SYSCONF_DIR}
        RENAME edge.toml COMPONENT edge)
install(FILES ${PROJECT_SOURCE_DIR}/drivers/dds/loopback.xml DESTINATION ${GRCONV_SYSCONF_DIR} RENAME cyclonedds.xml COMPONENT edge)
install(FILES ${PROJECT_SOURCE_DIR}/docs/deploy.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT edge)

# ---- cpack: grconv-edge (and grconv-tools on amd64), one .deb per component ----
if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(GRCONV_DEB_ARCH arm64)
else()
  set(GRCONV_DEB_ARCH amd64)
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/packaging/conffiles
     "${GRCONV_SYSCONF_DIR}/edge.toml\n${GRCONV_SYSCONF_DIR}/cyclonedds.xml\n")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME grconv-edge)
set(CPACK_PACKAGE_VENDOR "grconv-edge")
set(CPACK_PACKAGE_CONTACT "grconv-edge maintainers <grconv-edge@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "GR-ConvNet grasp detection on int8 CPU kernels, published over Cyclone DDS")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # grconv-edge_<version>_<arch>.deb, grconv-tools_<version>_<arch>.deb
set(CPACK_DEBIAN_EDGE_PACKAGE_NAME grconv-edge)
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME grconv-tools)
if(CMAKE_CROSSCOMPILING)
  set(CPACK_COMPONENTS_ALL edge)
else()
  set(CPACK_COMPONENTS_ALL edge tools)
endif()
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${GRCONV_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION science)
if(CMAKE_CROSSCOMPILING)
  # dpkg-shlibdeps needs the target's dpkg database, which the extracted arm64 sysroot does not have: name the
  # Debian 12 packages of the libraries the programs need (packaging/check_depends.py checks the list against
  # their ELF NEEDED entries; scripts/arm64_sysroot.sh unpacks these and more).
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1, libopencv-core406, \
libopencv-imgproc406, libopencv-imgcodecs406, libopencv-calib3d406, libddsc0debian (>= 0.10), libzip4")
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # Depends: from the linked OpenCV / Cyclone DDS / ... libraries
endif()
set(CPACK_DEBIAN_EDGE_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/packaging/conffiles)
set(CPACK_COMPONENT_EDGE_DESCRIPTION "GR-ConvNet grasp detection on int8 CPU kernels, published over Cyclone DDS
 The edge node (camera -> GR-ConvNet int8 -> grasps on DDS), its systemd unit, grconv-bench and grconv-echo,
 the bundled model, sample scenes and a loopback-only DDS configuration to start from.")
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "grconv-edge offline tools, host controller and simulators
 The grconv CLI (import, quantize, infer, eval, synth, train, calibrate, bench), the Baxter controller and the
 simulated Baxter and CAN drives.")
include(CPack)
