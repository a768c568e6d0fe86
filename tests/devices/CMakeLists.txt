# tests for devices/
