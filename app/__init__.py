"""vbic-demo: an interactive demo of vision-based impedance control.

Tsuji, Akamatsu, Hatagi, Kaneko, "Vision-Based Impedance Control for Robot
Manipulators". Equation numbers in docstrings refer to that paper; docs/design.md
restates the law as implemented, with the paper's equation numbers.
"""

__version__ = "0.1.0"
