//! What the integration tests share: the designed simulators they fly and the flights of
//! the closed-loop fingerprint. The closed-loop bench and the examples include the same
//! files with `#[path]`.

#![allow(dead_code)] // each test uses part of it

pub mod fingerprint_flights;
pub mod simulators;
