"""Closing the loop and scoring it: beats and tabs, decoders, retrieval, the simulator pool, metrics, the report."""
