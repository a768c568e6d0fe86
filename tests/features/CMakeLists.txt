# tests for features/
