# tests for cli/
