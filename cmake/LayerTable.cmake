# The layer table (README.md, "Layout"), lowest row first: each row's folder, its libraries and the rows they may
# link. A row may link earlier rows only; a library links only its own row and the rows named here, or the
# configure step fails (cmake/GrconvLayers.cmake). Programs, tests, benchmarks and fuzzers are no row: they link
# what they run, and the edge programs no offline tool (firmware-host/CMakeLists.txt).
#            row               folder                   libraries                                  may link
grconv_layer(kernels           FOLDER kernels/          TARGETS grconv::kernels)
grconv_layer(base              FOLDER model/base/       TARGETS grconv::base)
grconv_layer(runtime           FOLDER model/runtime/    TARGETS grconv::runtime_core grconv::runtime
                                                        MAY_LINK kernels base)
grconv_layer(tools             FOLDER model/tools/      TARGETS grconv::quantizer grconv::scenes grconv::tools grconv::train
                                                        MAY_LINK runtime kernels base)
grconv_layer(bench_peak        FOLDER bench/peak/       TARGETS grconv::bench_peak                 MAY_LINK kernels)
grconv_layer(calib             FOLDER calib/            TARGETS grconv::calib                      MAY_LINK base)
grconv_layer(dds               FOLDER drivers/dds/      TARGETS grconv::dds grconv_msgs            MAY_LINK base)
grconv_layer(robot             FOLDER drivers/robot/    TARGETS grconv::robot                      MAY_LINK base)
grconv_layer(robot_dds         FOLDER drivers/robot/dds/ TARGETS grconv::robot_dds                 MAY_LINK robot dds base)
grconv_layer(can               FOLDER drivers/can/      TARGETS grconv::can                        MAY_LINK robot base)
grconv_layer(camera_views      FOLDER drivers/camera/views/ TARGETS grconv::camera_views)
grconv_layer(ros1              FOLDER drivers/ros1/     TARGETS grconv::ros1 grconv::ros1_visuals
                                                        MAY_LINK camera_views robot dds calib base)
grconv_layer(camera            FOLDER drivers/camera/   TARGETS grconv::camera
                                                        MAY_LINK camera_views calib runtime base)
grconv_layer(camera_ros2       FOLDER drivers/camera/ros2/ TARGETS grconv::camera_ros2 grconv_camera_msgs
                                                        MAY_LINK camera camera_views dds base)
grconv_layer(camera_ros1       FOLDER drivers/camera/ros1/ TARGETS grconv::camera_ros1         MAY_LINK camera ros1)
grconv_layer(camera_synthetic  FOLDER drivers/camera/synthetic/ TARGETS grconv::camera_synthetic
                                                        MAY_LINK camera tools)
grconv_layer(programs          FOLDER firmware-host/    TARGETS grconv::program_common grconv::bench_command
                                                                grconv::edge_node grconv::controller
                                                        MAY_LINK camera_ros1 camera_ros2 camera ros1 can robot_dds robot
                                                                 dds calib bench_peak runtime kernels base)
