//! Physics-engine harnesses (rapier2d) that play nature for the planner's
//! independent checks: a squeeze between parallel jaws ([`squeeze`]) and a
//! tilt of a tray ([`tray`]). They take plain geometry (vertices, friction,
//! tray size) and share no code with the planner's mechanics models: the
//! domains' `validate` modules compare the two.

pub mod squeeze;
pub mod tray;
