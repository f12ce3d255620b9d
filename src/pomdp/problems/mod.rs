//! Standard benchmark problems used to validate the planners.

pub mod rock_sample;
pub mod tiger;
