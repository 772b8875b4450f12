# One end effector's state, on /robot/end_effector/<limb>_gripper/state.
time timestamp
uint32 id          # the id every command must carry

# The flags below are tristate.
  uint8   STATE_FALSE = 0
  uint8   STATE_TRUE = 1
  uint8   STATE_UNKNOWN = 2   # the end effector does not report it
uint8 enabled
uint8 calibrated
uint8 ready        # can take another command
uint8 moving
uint8 gripping     # holding something
uint8 missed       # closed fully without meeting an object
uint8 error
uint8 reverse      # open and closed swapped

float32 position   # % of the stroke
  float32 POSITION_CLOSED = 0.0
  float32 POSITION_OPEN   = 100.0
float32 force      # % of the maximum
  float32 FORCE_MIN = 0.0
  float32 FORCE_MAX = 100.0

string state       # further state as JSON
string command     # the command being carried out
string command_sender
uint32 command_sequence
