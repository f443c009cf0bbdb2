"""What the input tests of both folders share: the A4's condition on the command line and a
campaign file to break (tests/unit/test_inputs.py, tests/jsbsim/test_inputs.py)."""

A4 = ["A4", "--altitude", "15000", "--mach", "0.7"]

CAMPAIGN = """
[campaign]
name = "bad"
duration = 20.0

[conditions.cruise]
altitude_ft = 15000
mach = 0.7

[manoeuvres.doublet]
input = "elevator"
shape = "doublet"
width = 1.0

[manoeuvres.step]
input = "throttle"
shape = "step"
start = 1.0

[[matrix]]
aircraft = ["A4"]
conditions = ["cruise"]
manoeuvres = ["doublet", "step"]
amplitudes = { elevator = ["0.5deg"], throttle = ["2%"] }
"""
