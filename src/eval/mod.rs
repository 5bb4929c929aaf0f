//! Evaluation against truth: how well the chain's estimates from the observation agree with
//! what really happened. Only this layer (and the report) reads a demonstration's truth.

pub mod caption;
pub mod chain;
pub mod depth;
pub mod mutate;
pub mod observation;
pub mod shard;
pub mod track;
