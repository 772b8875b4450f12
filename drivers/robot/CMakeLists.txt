# The arm as the controller sees it (RobotInterface), shared checks, a limb's joints by name.
grconv_library(robot DEPS grconv::calib grconv::base)
