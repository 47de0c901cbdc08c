"""The sim-to-real diagnosis: collect trial logs, compare them with the simulation stage by
stage, and name the unmodelled effect that explains the gap (docs/diagnosis.md)."""
