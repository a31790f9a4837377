"""Bundled robot descriptions (data only); ``servobot.toml`` is the default robot."""
