"""The learning benchmark (``mhbp benchmark learning``): agents as presets, runs through the sweep
machinery, per-agent statistics with bootstrap intervals, the summary files and the plot."""
