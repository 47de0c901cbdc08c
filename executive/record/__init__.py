"""Records of a mission: the trial log, the report, the rerun recording."""
