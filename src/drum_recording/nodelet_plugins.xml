<library path="lib/libtrial_recorder_nodelet">
  <class name="drum_recording/TrialRecorderNodelet" type="drum_recording::TrialRecorderNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The long-lived trial recorder (the trial_recorder node's TrialRecorder): ~start opens a bag of
      every topic of ~topics, ~stop closes it once the trial's streams are complete.</description>
  </class>
</library>
