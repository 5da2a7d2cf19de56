# Benchmarks: built with the tests, never run by ctest.
