//! The core's integration tests, one module per subject, linked into one test binary: the
//! release profile links with fat LTO, and one binary instead of fourteen took
//! `cargo test --release --no-run` after the wheel's build from 5 min 18 s to 50 s on the
//! 2-core machine (the 69 tests themselves run in about 3 s).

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
