"""Networks beside the paper's autoencoder (model.py)."""
