//! Standard benchmark problems used to validate the planners. `tiger_n` and `tag` are
//! written only against the public traits (problems the planners were never tuned on).

pub mod rock_sample;
pub mod tag;
pub mod tiger;
pub mod tiger_n;
