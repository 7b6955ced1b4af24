"""What to fly: a scenario's sections and their settings, loading and validating scenario and
sweep files (the one place that parses YAML), and sampling sweep points."""
