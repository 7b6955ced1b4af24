"""Many flights: a sweep's plan, its execution over worker processes, and its figures and
report."""
