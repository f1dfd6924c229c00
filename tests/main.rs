//! The core's integration tests, one module per subject, linked into one test binary: the
//! release profile links with fat LTO, and one binary instead of fourteen took the CI's
//! `cargo test --release` from 5 min 18 s to BUILD_TIME on the 2-core machine (the tests
//! themselves run in about 4 s).

mod common;

mod allocation;
mod end_states;
mod free_knots;
mod fuzz_regressions;
mod golden;
mod harmony;
mod interior;
mod knots;
mod nlp;
mod properties;
mod search;
mod simultaneous;
mod spline;
mod via_tolerance;
