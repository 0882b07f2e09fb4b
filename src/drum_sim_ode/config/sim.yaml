# Private parameters of drum_sim (loaded into the node by launch/sim.launch). Every one is optional; the values
# here are the defaults. The node also reads the global robot_description, kit_description and ready_pose/<joint>
# that drum_description/launch/description.launch loads. A bad value stops the node with an error naming it.

# --- physics ---------------------------------------------------------------------------------------------------
physics_step: 0.001           # s, fixed ODE step; every period below must be a whole number of steps
gravity: -9.81                # m/s^2 along the base z axis
solver: dantzig               # dantzig: dWorldStep (exact LCP) | quick: dWorldQuickStep (iterative, looser)
quick_iterations: 50          # iterations of the quick solver
erp: 0.2                      # share of a joint's position error ODE corrects per step
cfm: 1.0e-9                   # constraint force mixing (softness of every constraint)
contact_friction: 0.6         # Coulomb friction of a stick tip on a drum surface
contact_bounce_velocity: 0.05 # m/s: slower impacts do not bounce (restitution per drum is in the kit)
surface_thickness: 0.02       # m, depth of each playing surface's collision cylinder (more than a step's travel)
fast_path: true               # compute directly the steps ODE's solver has nothing to decide (no contact, no joint
                              # at a stop, no motor near its effort limit); false: dWorldStep for every step

# --- joint position control --------------------------------------------------------------------------------------
position_gain: 200.0          # 1/s: share of the tracking error a joint motor removes per second (at most 1/step)
gravity_compensation: true    # hold the arms against gravity as Baxter does, on top of the motors (each of which keeps
                              # its whole URDF effort limit for motion); /joint_states effort is the sum of the two

# --- contacts ----------------------------------------------------------------------------------------------------
rearm_height: 0.005           # m a tip must rise above a surface after a strike before it can strike it again

# --- time and publishing -------------------------------------------------------------------------------------------
real_time_factor: 0.0         # 0: as fast as possible; 1.0: real time; 2.0: twice real time
clock_rate: 50.0              # Hz of sim time: /clock while running (0: only when a trial starts and ends); every
                              # node on sim time takes each /clock, so no finer than the data needs: the frame rate
paused_clock_rate: 100.0      # Hz of wall time: /clock repeated while paused, so late joiners (the planner) learn the time
joint_state_rate: 200.0       # Hz of sim time: /joint_states (positions, velocities, efforts); 0 = off
tf_rate: 50.0                 # Hz of sim time: /tf of the moving links (fixed links and drums: /tf_static); 0 = off
hits_window: 0.01             # s: /drum/hits windows, aligned to multiples from sim time 0, published even when empty

# --- head camera ---------------------------------------------------------------------------------------------------
camera:
  rate: 50.0                  # Hz of sim time: /head_camera/image_raw and camera_info; 0 = no camera
  size: 64                    # pixels, square images (the original used 50x50 and 120x120: camera/size 50 or 120);
                              # camera/width and camera/height, when set, override it for a non-square image
  horizontal_fov: 1.3         # rad
  frame: head_camera_optical  # the URDF link it looks from (z forward, x right, y down)
  floor_height: -0.93         # m in the base frame, where the drawn floor is

# --- trials ----------------------------------------------------------------------------------------------------------
tail: 0.5                     # s held after the trajectory's last point before the trial is done
wait_for_subscribers: []      # topics that must each have a subscriber, and be connected to every subscriber the
                              # master lists, before time runs, e.g. [/joint_states, /drum/hits]
wait_for_nodes: []            # nodes that must also subscribe to one of those topics first, e.g. [/drum_synth]
                              # (for a launch file, where every node starts at once)
exit_when_done: false         # true: exit after the first trial; false: reset to the ready pose and pause for the next
exit_delay: 0.5               # s of wall time to let the last messages reach subscribers before exiting
