pub mod acoustic;
pub mod control;
pub mod engine;
pub mod scenario;
pub mod topology;
pub mod vehicle;
