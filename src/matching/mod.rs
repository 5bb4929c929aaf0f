//! Matching verbal instructions to motion descriptions (section IV-D of the paper).
