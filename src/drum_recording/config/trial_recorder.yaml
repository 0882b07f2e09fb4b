# Private parameters of trial_recorder (the node, or the nodelet drum_recording/TrialRecorderNodelet). The values here
# are the defaults; ~topics (the topics to record, a list, required) and ~latched_topics (those re-written at the
# start of every bag) are set by whoever starts it (drum_learning's ros/rosworker.py).

# s of wall time ~stop waits, once the tracked streams cover the trial's end and every message received has been
# written, for messages sent before those over connections of their own (tf, camera_info and /clock from a simulator
# in another process). 0 where every publisher is in the recorder's process (trial_pipeline): the messages are then in
# its queue, in the order they were published.
grace: 0.02
