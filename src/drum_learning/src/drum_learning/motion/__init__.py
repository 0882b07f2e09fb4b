"""Motion made from what the recordings show: models that turn desired events into joint angles."""
