//! undertow: a simulator of underwater complexes (surface vessel, tethers, cage, ROVs in water).
//!
//! This facade re-exports the workspace crates so that examples and cross-crate tests can use one
//! name. Data flows top to bottom: scene file ([`scene`]) -> validated model ([`graph`]) ->
//! coupled state -> integrator ([`ode`]) -> outputs ([`cli`], [`plot`]).
pub use undertow_body as body;
pub use undertow_cli as cli;
pub use undertow_control as control;
pub use undertow_core as core;
pub use undertow_graph as graph;
pub use undertow_ocean as ocean;
pub use undertow_ode as ode;
pub use undertow_plot as plot;
pub use undertow_scene as scene;
pub use undertow_sim as sim;
pub use undertow_tether as tether;
