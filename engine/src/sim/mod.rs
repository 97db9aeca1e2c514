//! The simulated lockbox: a layout's mechanism at continuous positions behind the [`Robot`]
//! seam, and how a robot perceives a lock.
//!
//! [`SimRobot`] is one [`Robot`] among others (a real robot implements the same trait); the
//! trial never sees which it drives. Nothing here does I/O.
//!
//! [`Robot`]: crate::robot::Robot

pub(crate) mod detection;
pub(crate) mod simulated;

pub use detection::DetectionMode;
pub use simulated::SimRobot;
