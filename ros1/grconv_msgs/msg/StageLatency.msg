# Milliseconds spent per stage on one frame (CLOCK_MONOTONIC differences).
float32 queue_ms       # frame captured -> processing started (waiting for the worker)
float32 preprocess_ms  # inpaint, crop, normalise
float32 network_ms     # GR-ConvNet forward pass
float32 decode_ms      # blur, peaks, rectangles
float32 deproject_ms   # pixel + depth -> camera frame
float32 total_ms       # frame captured -> sample handed to DDS
