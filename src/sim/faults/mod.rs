//! The faults room: the injector that breaks UAVs, sensors and links on schedule
//! ([`inject`], Stage::Flight) and the fault monitor that detects losses from the
//! broadcasts alone and rebuilds the formation ([`monitor`], Stage::Control).

pub mod inject;
pub mod monitor;

pub use inject::FaultInjector;
pub use monitor::FaultMonitor;
