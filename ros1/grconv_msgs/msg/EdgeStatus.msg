# The edge node's health, once a second. Topic: /grconv/status, or /<ns>/grconv/status per camera.
uint32 MAX_CAMERA_ID=64
uint32 MAX_SOURCE=4096        # "replay:" + a path (PATH_MAX)
uint32 MAX_STATE=32
uint32 MAX_MESSAGE=1024       # longer warnings are cut to this length by the edge node
uint32 MAX_MODEL_HASH=16
uint32 MAX_MODEL=256
uint32 MAX_ISA=32

std_msgs/Header header
string camera_id
string source           # e.g. "cornell:/data/cornell"
string state              # "starting" | "running" | "waiting-for-source" | "finished" | "error"
string message          # last warning or error, "" when none
string model_hash         # CRC-32 of the model file, 8 hex digits
string model             # the executor, e.g. "int8 avx512vnni x2"
string isa
uint32 threads
float32 camera_rate_hz        # frames delivered by the source over the last window
float32 publish_rate_hz       # GraspArray samples published over the last window
uint64 frames_captured
uint64 frames_published
uint64 frames_dropped         # replaced by a newer frame before the worker took them
uint64 frames_corrupt         # unreadable, wrong size or no valid depth: logged and skipped
uint64 frames_failed          # the pipeline rejected them (logged and skipped)
uint32 window_frames          # frames behind the percentiles below
StageLatency p50
StageLatency p90
StageLatency p99
StageLatency max
float64 uptime_s
