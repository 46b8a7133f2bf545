"""Episodic tasks of the environment (``[task]``): resets, checks, rewards, and measuring them."""
