"""The Python API (``import vbic_demo as vb``): presets, runs, figures, eq. 14 read-outs, the app."""
