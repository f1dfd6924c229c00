//! The core's integration tests, one module per subject, linked into one test binary
//! instead of fourteen: each binary is a link of the core and its dependencies, which under
//! the release profile's fat LTO is slow. (In CI the dependencies' compilation dominates the
//! build either way: `.ci/run` builds these tests in its `ci` profile, beside the wheel.)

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
