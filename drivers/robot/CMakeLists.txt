# The arm as the controller sees it (RobotInterface, a joint layout given at configure time), shared checks, an
# arm's joints by name. No kinematics: the controller's model (calib/kinematics) stays above this layer.
grconv_library(robot DEPS grconv::base)
