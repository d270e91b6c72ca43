# Cross-module integration tests and tests of the vloc binary.
