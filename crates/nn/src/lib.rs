//! gadrl's networks: runtime-sized MLPs on dfdx (forward and autodiff), Adam and RMSprop on
//! the flat parameter buffers, gradient-norm clipping, the running normaliser, the
//! deterministic actor head and the diagonal Gaussian policy.
//!
//! The only crate that uses dfdx, so the hot path can be tuned (or the library swapped) in
//! one place. The agents' hot path ([`heads`]) runs on [`native`]-style forward and backward
//! passes over the [`gemm`] layer (faer's matmul) with reused workspaces
//! — no allocation per update — because dfdx allocates every op's output and every gradient
//! and computes gradients for every tensor on the tape (including a critic's weights in the
//! actor's step); the dfdx path (`Mlp::forward` with a tape) stays as the general tensor API
//! and as the reference the native passes are tested against. Parameters live in flat host
//! buffers (Adam, Polyak averaging, save/load and the native passes use them); the dfdx
//! tensors are built from them when the tensor API needs them. Adam, RMSprop and Polyak
//! averaging run in the CPU's widest SIMD. The native passes, Adam and Polyak averaging flush
//! subnormal floats to zero ([`FlushDenormals`]), which training otherwise produces and which
//! slow x86 arithmetic down many times.
#![deny(missing_docs)]

mod actor_critic;
mod adam;
pub mod clip;
pub mod denormals;
mod elementwise;
pub mod gaussian;
pub mod gemm;
pub mod heads;
mod init;
mod mlp;
pub mod native;
mod normalizer;
pub mod on_policy;
pub mod on_policy_agent;
mod output_gradients;
mod rmsprop;
mod rows;
mod saved_agent;
pub mod schedule;

pub use actor_critic::{
    ActorCritic, ActorCriticShape, ActorCriticSnapshot, ActorCriticWorkspace, NonFinite,
    PartsOptimizer, StepRule,
};
pub use adam::{Adam, AdamSettings};
pub use denormals::FlushDenormals;
pub use heads::HeadWorkspace;
pub use init::{standard_normal, Init};
pub use mlp::{Activation, Batch, Mlp, MlpSnapshot, Tracked};
pub use native::{Trace, Workspace};
pub use normalizer::{Normalizer, NormalizerSnapshot};
pub use on_policy::{Collected, OnPolicyBuffer, OnPolicyRollout};
pub use on_policy_agent::{
    check_on_policy_fields, NetworkSettings, OnPolicyAgent, OnPolicyFields, OnPolicyUpdate,
    RolloutSettings, UpdateReport,
};
pub use output_gradients::{normalize_advantages, OutputGradients};
pub use rmsprop::{Rmsprop, RmspropSettings};
pub use rows::{pack_rows, pack_rows_into};
pub use saved_agent::{read_saved_agent, write_saved_agent, SavedAgentFile};
pub use schedule::{join_halves, HalvesWorkspace};

/// The dfdx device every network runs on.
pub type Device = dfdx::tensor::Cpu;

/// What can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    /// Inputs or saved weights of the wrong size.
    #[error("shape mismatch: {0}")]
    Shape(String),
}
