"""The GUI panel: folders, controls, plots, read-outs and the events their callbacks post."""
