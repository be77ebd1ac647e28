# tests/ mirrors the source folders.
