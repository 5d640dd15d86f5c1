//! Lip dynamics (physics notes §2): the chain of conveyor-driven mass–spring–dampers, the
//! blade in motion (a body carrying a light lip, [`body`] and [`two_layer`]), the friction
//! laws that drive them, the RK4 stability limit, the time integrators and the linear
//! stability of steady sliding (modes).
pub mod body;
pub mod chain;
pub mod friction;
pub mod integrate;
pub mod modes;
pub mod stability;
pub mod two_layer;
