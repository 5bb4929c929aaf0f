//! Evaluation against truth: how well the chain's estimates from the observation agree with
//! what really happened. Only this layer (and the report) reads a demonstration's truth.

pub mod caption;
pub mod chain;
pub mod depth;
pub mod mutate;
pub mod observation;
pub mod shard;
pub mod track;

/// The `q` quantile of sorted values by nearest rank (the value at `(n - 1) q` rounded);
/// none for no values.
pub(crate) fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    Some(sorted[(last as f64 * q).round() as usize])
}
