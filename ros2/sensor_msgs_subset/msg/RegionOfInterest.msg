# sensor_msgs/msg/RegionOfInterest as ROS 2 defines it: a sub-window of an image.

uint32 x_offset  # leftmost pixel of the ROI (0 if the ROI includes the left edge of the image)
uint32 y_offset  # topmost pixel of the ROI (0 if the ROI includes the top edge of the image)
uint32 height    # height of ROI
uint32 width     # width of ROI

# True if a distinct rectified ROI should be calculated from the "raw" ROI in this message.
bool do_rectify
