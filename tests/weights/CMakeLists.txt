# tests for weights/
