//! What a run gives its user (the last step): the result and its files.
//!
//! Takes what the earlier steps decided and gives the [`output::Report`] in the shape of the
//! result JSON, the pictures of [`plot`] and the ParaView and OVITO files of [`viewers`].
//! Nothing earlier imports it.

pub mod output;
pub mod plot;
pub mod viewers;
