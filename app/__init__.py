"""vbic-demo: an interactive demo of vision-based impedance control.

Tsuji, Akamatsu, Hatagi, Kaneko, "Vision-Based Impedance Control for Robot
Manipulators". Equation numbers in docstrings refer to that paper; the
restatement in DESIGN.md fixes the garbled ones.
"""

__version__ = "0.1.0"
