//! Time integration: explicit embedded Runge-Kutta pairs with dense output, generic over the
//! tableau (`rk`), a stiff Rosenbrock method in the same form (`rodas4`), their step-size
//! controller, and the slack-variable step that lands a trajectory on an event surface.

pub mod controller;
pub mod dop853;
pub mod dp5;
pub mod lazy;
pub mod rk;
pub mod rodas4;
pub mod slack;
pub mod stepper;
pub mod tsit5;
pub mod vern6;
