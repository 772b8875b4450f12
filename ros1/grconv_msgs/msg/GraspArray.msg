# The grasps of one camera frame, best first. Topic: /grconv/grasps, or /<ns>/grconv/grasps per camera.
# Publishers refuse longer strings and sequences than the bounds below.
uint32 MAX_GRASPS=64          # grconv-edge --grasps allows 1..64
uint32 MAX_CAMERA_ID=64
uint32 MAX_SOURCE_FRAME=255   # a file stem (NAME_MAX)

std_msgs/Header header        # stamp: camera capture time; frame_id: camera optical frame
uint64 frame_number           # source frame count from 0 (gaps = frames dropped or skipped)
string camera_id
string source_frame      # replay: the file stem (e.g. "pcd0190"); live: ""
uint32 image_width
uint32 image_height
int32 roi_x                   # the image region the network saw (resized to its input size)
int32 roi_y
int32 roi_width
int32 roi_height
StageLatency latency
Grasp[] grasps            # best first
