//! A scene frozen after its build, shared by several runs: the model, from which each run
//! takes its own data (as MuJoCo's `mjModel` and `mjData`, Drake's `System` and `Context`).
//!
//! What a run changes lives in its [`Graph`]: the port table, each component's evaluation
//! buffers (a tether's tensions and end forces), its held inputs and its running statistics.
//! No component keeps anything else between calls: a body publishes its ports from the state
//! and the environment the graph passes in, and its ports' cross inverse masses are computed
//! from the state, not kept from the last publish. So runs made from one model never share
//! anything mutable, and one model can serve rollouts on several threads at once.
//!
//! A run's data is the model's components copied as built; the copies share the components'
//! parameters (a body's model and plan, a tether's parameters, the seabed and obstacles are
//! behind `Arc`) and own only what a run changes.

use crate::graph::Graph;

/// A scene as built, never run: make a run's [`Graph`] with [`Model::data`].
pub struct Model {
    built: Graph,
}

impl Model {
    /// The model of a scene just built (a graph that has not been run yet: what it holds now
    /// is what every [`Model::data`] starts from).
    pub fn new(built: Graph) -> Self {
        Self { built }
    }

    /// The data of a new run: the scene at its initial state, sharing nothing mutable with
    /// the model or any other run's data.
    pub fn data(&self) -> Graph {
        self.built.clone()
    }

    /// The scene (columns, components, the initial state, the environment).
    pub fn graph(&self) -> &Graph {
        &self.built
    }
}
