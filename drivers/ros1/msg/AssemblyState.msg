# The robot's overall state, on /robot/state (RSDK 1.2 layout; RSDK 1.1 and older lack `ready`).
bool ready     # enabled and able to move (not homing, not stopped)
bool enabled   # motors powered
bool stopped   # an e-stop is asserted
bool error     # some part of the robot reports an error

# What the e-stop button is doing.
uint8  estop_button
  uint8   ESTOP_BUTTON_UNPRESSED = 0
  uint8   ESTOP_BUTTON_PRESSED   = 1
  uint8   ESTOP_BUTTON_UNKNOWN   = 2   # the stop did not come from the button
  uint8   ESTOP_BUTTON_RELEASED  = 3   # released, but the robot is still stopped

# Who asserted the e-stop (meaningful while `stopped`).
uint8  estop_source
  uint8  ESTOP_SOURCE_NONE      = 0
  uint8  ESTOP_SOURCE_USER      = 1   # the red button
  uint8  ESTOP_SOURCE_UNKNOWN   = 2
  uint8  ESTOP_SOURCE_FAULT     = 3   # a motor controller saw a joint fault
  uint8  ESTOP_SOURCE_BRAIN     = 4   # the motor controllers lost the main computer's heartbeat
