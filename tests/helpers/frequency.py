"""A frequency-sweep campaign file: tests/campaign/test_spec.py breaks it,
tests/jsbsim/validation/test_frequency.py runs it."""

CAMPAIGN = """
[campaign]
name = "freq"

[conditions.cruise]
altitude_ft = 15000
mach = 0.7

[manoeuvres.sweep]
kind = "frequency"
input = "elevator"
shape = "chirp"
band = [1.0, 10.0]
duration = 60

[[matrix]]
aircraft = ["A4"]
conditions = ["cruise"]
manoeuvres = ["sweep"]
amplitudes = { elevator = ["0.2deg", "3deg"] }
"""
