# Service tests (filled in with the daemon).
