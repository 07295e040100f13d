//! What the curve tests share.

pub mod speed_quartic;
