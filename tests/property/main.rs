//! Property tests of the kernel (proptest). Each property states its parameter domain and
//! the error budget its tolerance comes from.

mod agreement;
mod analysis;
mod batch;
mod jacobian;
mod reversibility;
mod schema;
mod steady;
mod symmetry;
