"""drum_learning: multimodal drumming data from rosbags, and the integration network that learns from it."""
