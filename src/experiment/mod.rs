//! Experiments (§4).
