# tests for ik/
