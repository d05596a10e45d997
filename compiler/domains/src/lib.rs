//! The task domains of gwn and everything the `gwn` commands do with a
//! task: task files ([`source`], [`registry`]), the three domains (each in
//! its folder: task file, model, game, checker, simulated rig, pictures,
//! physics validation), the explicit-state engine the finite and tray
//! domains share ([`explicit`]), the shared part geometry ([`part`]), reports
//! ([`report`]), simulation natures ([`simulate`]), text and Graphviz
//! ([`render`]), graphs and SVG ([`graph`], [`svg`]) and atomic output
//! ([`files`]).
//!
//! A domain implements [`task::Task`] for its task and registers its parser
//! once in [`registry::DOMAINS`]; the planner it plans with is
//! `gwn_planner`, and the physics engine its validation runs is
//! `gwn_physics`.

pub mod explicit;
pub mod files;
pub mod finite;
pub mod graph;
pub mod part;
pub mod ranges;
pub mod registry;
pub mod render;
pub mod report;
pub mod simulate;
pub mod source;
pub mod squeeze;
pub mod svg;
pub mod task;
pub mod tray;
