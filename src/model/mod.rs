//! The static model: robot profiles, kinematics of the disk chain, per-disk poses, cable
//! displacements and the equilibrium solver. Pure numerics that use no other module of
//! cablescope; the only I/O is reading a profile.

pub mod disks;
pub mod equilibrium;
pub mod kinematics;
pub mod profile;
pub mod robot;

pub use disks::{DiskReport, disks};
pub use equilibrium::{
    Equilibrium, Evaluation, SolveError, SolverOptions, evaluate, rest_equilibrium,
    solve_equilibrium,
};
pub use profile::{BUILTIN_PROFILES, MAX_DISKS, Profile, ProfileError};
pub use robot::{ChannelKind, Robot};
