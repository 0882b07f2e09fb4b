# One stick-on-drum strike found by the simulator's contact detector.
time stamp                      # exact onset, interpolated inside the physics step
string drum                     # kit code
string stick                    # left | right
float64 speed                   # normal impact speed, m/s
geometry_msgs/Point position    # contact point in the drum's frame (z = 0 on the playing surface)
