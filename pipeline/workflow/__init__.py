"""What a command runs end to end: a study (calibration, then the sweep, then
its report), synthetic measurements with a hidden effect, and the proof of
the loop on them."""
