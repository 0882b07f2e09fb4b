"""The dataset: trials cut into per-frame multimodal arrays, their audio features, and generated tabs."""
