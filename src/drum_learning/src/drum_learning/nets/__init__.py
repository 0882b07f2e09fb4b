"""The networks: the paper's autoencoder, the event network, and inference with a trained autoencoder."""
