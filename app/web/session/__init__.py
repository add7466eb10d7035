"""One browser tab: its state, the handlers of its events and the frame it publishes."""
