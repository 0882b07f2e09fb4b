"""Reading what the system records and what training writes: trial bags and checkpoints."""
