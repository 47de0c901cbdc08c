"""Training the project's models on simulated data: each a seeded, reproducible command."""
