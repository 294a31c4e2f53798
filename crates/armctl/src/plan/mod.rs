//! Joint-space motion planning (the paper's chapter 5 and the replanning rules of chapter 6).
//!
//! This module depends on nothing else in the crate.
