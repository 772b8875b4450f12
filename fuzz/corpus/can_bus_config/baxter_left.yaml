# CANopen CiA 402 bus for a Baxter-style left limb: one drive per joint plus the gripper.
# Joint limits and speed limits are Baxter's (docs/contract.md, "Robot"). Encoders: 17-bit (131072 counts/rev) on the motor,
# behind a 100:1 (shoulder, elbow) or 50:1 (wrist) gear; the gripper is a linear axis in micrometres.
# Keys: docs/can.md.
bus:
  sync_period_ms: 10          # SYNC at 100 Hz: RPDO targets apply and TPDO feedback is sampled on each SYNC
  heartbeat_period_ms: 20     # written to every drive's 0x1017
  heartbeat_timeout_ms: 150   # heartbeat consumer: a drive silent this long stops the arm (7 periods: a
                              # simulated bus in a VM sees whole-machine stalls of up to 100 ms)
  boot_timeout_ms: 1000
  sdo_timeout_ms: 200
  enable_timeout_ms: 2000
nodes:
  - {name: left_s0, node_id: 1, encoder_counts_per_rev: 131072, gear_ratio: 100, min: -1.7016, max: 1.7016, max_velocity: 2.0, following_error_window: 0.1}
  - {name: left_s1, node_id: 2, encoder_counts_per_rev: 131072, gear_ratio: 100, min: -2.147, max: 1.047, max_velocity: 2.0, following_error_window: 0.1}
  - {name: left_e0, node_id: 3, encoder_counts_per_rev: 131072, gear_ratio: 100, min: -3.0541, max: 3.0541, max_velocity: 2.0, following_error_window: 0.1}
  - {name: left_e1, node_id: 4, encoder_counts_per_rev: 131072, gear_ratio: 100, direction: -1, min: -0.05, max: 2.618, max_velocity: 2.0, following_error_window: 0.1}
  - {name: left_w0, node_id: 5, encoder_counts_per_rev: 131072, gear_ratio: 50, min: -3.059, max: 3.059, max_velocity: 4.0, following_error_window: 0.2}
  - {name: left_w1, node_id: 6, encoder_counts_per_rev: 131072, gear_ratio: 50, min: -1.5707, max: 2.094, max_velocity: 4.0, following_error_window: 0.2}
  - {name: left_w2, node_id: 7, encoder_counts_per_rev: 131072, gear_ratio: 50, zero_offset_counts: 1000, min: -3.059, max: 3.059, max_velocity: 4.0, following_error_window: 0.2}
  - {name: left_gripper, node_id: 8, unit: m, counts_per_unit: 1000000, min: 0.0, max: 0.1, max_velocity: 0.1, following_error_window: 0.02}
