//! The subcommands of the `kinema` binary, one file a job.

pub(crate) mod export;
pub(crate) mod fit;
pub(crate) mod sample;
#[cfg(feature = "viewer")]
pub(crate) mod window;
