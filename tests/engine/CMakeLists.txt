# tests for engine/
