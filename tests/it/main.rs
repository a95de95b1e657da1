//! The integration tests in one binary: one module per area (the catalogue is in
//! docs/testing.md), with the shared helpers in `common`. One binary links the crate and
//! rapier once instead of once per file; `cargo test --locked --test it NAME` runs the tests
//! whose path contains NAME (a module, as `golden`, or one test). Two tests keep binaries of
//! their own, being process-wide: `tests/alloc.rs` (its counting global allocator must not
//! cover the rest) and `tests/search_accounting.rs` (it counts every rollout the process starts).

mod common;

mod activation_start;
mod annealing;
mod bench;
mod budget;
mod calibrate;
mod ceiling;
mod cli;
mod contact;
mod controller;
mod fit;
mod fuzz;
mod golden;
mod honest;
mod hunt_crossley;
mod measurement;
mod outcomes;
mod physics;
mod predict;
mod regressions;
mod report;
mod repository;
mod robustness;
mod scenes;
mod search;
mod serve;
mod serve_browser;
mod sweep;
mod tendons;
