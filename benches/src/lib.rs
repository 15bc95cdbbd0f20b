//! Shared problem generators for the criterion benchmarks.
