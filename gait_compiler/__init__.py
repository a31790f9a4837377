"""The gait compiler: expanded activation sequences lowered to the sequencer's ROM image."""
