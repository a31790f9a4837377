"""Amaranth HDL: the gait sequencer and the 12-channel servo-PWM generator."""
